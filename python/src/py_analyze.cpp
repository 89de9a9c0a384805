// sailsim.analyze: the linear closed-loop analysis of sail_analyze --json, as a dict.
#include <algorithm>
#include <cmath>
#include <complex>

#include "common.h"
#include "sail/controllers/closed_loop_analysis.h"

namespace sailpy {
namespace {

py::dict analyze(py::object modelObj, const std::string& controller, py::object modes, double k,
                 double kPrime, py::object kV, bool eigenvalues) {
  if (!py::isinstance<PyModel>(modelObj))
    modelObj = py::module_::import("sailsim").attr("Model").attr("load")(
        py::module_::import("os").attr("fspath")(modelObj));
  const PyModel model = modelObj.cast<PyModel>();
  int n = -1;
  if (!modes.is_none()) {
    n = modes.cast<int>();
    if (n < 0)
      throw py::value_error("analyze: modes = " + std::to_string(n) + ": expected an integer >= 0");
  }
  sail::Gains gains;
  gains.k = k;
  gains.kPrime = kPrime;
  if (!kV.is_none()) gains.kV = kV.cast<double>();

  sail::ClosedLoopAnalysis r;
  sail::ControllerType type;
  translateErrors([&] {
    type = sail::parseControllerType(controller);
    const sail::ControlModel cm = sail::ControlModel::fromModalModel(model.model, n);
    py::gil_scoped_release nogil;
    r = sail::analyzeClosedLoop(type, cm, gains);
    return 0;
  });

  // The report of sail_analyze --json itself (one function serves both), as a dict; the
  // eigenvalues, [re, im] pairs there, become a complex NumPy array in the same order.
  const std::string model_name = model.path.empty() ? model.model.source() : model.path;
  py::dict j = py::module_::import("json").attr("loads")(
      sail::closedLoopReportJson(type, gains, r, model_name, false));
  if (eigenvalues) {
    const auto s = sail::sortedByRealPart(r.eigenvalues);
    py::array_t<std::complex<double>> e(static_cast<py::ssize_t>(s.size()));
    std::copy(s.begin(), s.end(), e.mutable_data());
    j["eigenvalues"] = e;
  }
  return j;
}

}  // namespace

void bindAnalyze(py::module_& m) {
  m.def("analyze", &analyze, py::arg("model"), py::arg("controller"), py::arg("modes") = py::none(),
        py::arg("k") = 5.0, py::arg("k_prime") = 2500.0, py::arg("k_v") = py::none(),
        py::arg("eigenvalues") = true,
        R"(Linear closed-loop analysis of a controller (what `sail_analyze --json` prints).

model: a Model or a model file; controller: 'attitude', 'av1' or 'av2'; modes: elastic modes
kept (default all); k [N m], k_prime [N m s/rad], k_v [N s/m] (None: k'/(2 L_b^2)).
Returns a dict with sail_analyze's keys; 'eigenvalues' [1/s] is a complex NumPy array of all
2(6+N) closed-loop eigenvalues sorted by real part (then imaginary part), descending.
Raises ValueError for a bad controller name, mode count or gains.)");
}

}  // namespace sailpy
