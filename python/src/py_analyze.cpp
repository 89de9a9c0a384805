// sailsim.analyze: the linear closed-loop analysis of sail_analyze --json, as a dict.
#include "common.h"

#include <algorithm>
#include <cmath>
#include <complex>

#include "sail/closed_loop_analysis.h"

namespace sailpy {
namespace {

py::dict splitDict(const sail::DampingSplit& s) {
  py::dict d;
  d["reassembly_error"] = s.reassemblyError;
  d["positive_part_min_eig"] = s.P_minEig;
  d["trajectory_term_max_eig"] = s.N_maxEig;
  d["skew_part_symmetry_error"] = s.S_symmetryError;
  return d;
}

py::dict analyze(py::object modelObj, const std::string& controller, py::object modes, double k,
                 double kPrime, py::object kV, bool eigenvalues) {
  if (!py::isinstance<PyModel>(modelObj))
    modelObj = py::module_::import("sailsim").attr("Model").attr("load")(
        py::module_::import("os").attr("fspath")(modelObj));
  const PyModel model = modelObj.cast<PyModel>();
  int n = -1;
  if (!modes.is_none()) {
    n = modes.cast<int>();
    if (n < 0) throw py::value_error("analyze: modes = " + std::to_string(n) + ": expected an integer >= 0");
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

  // The same keys and order as sail_analyze --json (controllers/src/sail_analyze.cpp); the
  // eigenvalues sorted by real part, then imaginary part, descending, as there.
  py::dict j;
  j["controller"] = sail::toString(type);
  j["modes"] = r.modes;
  j["model"] = model.path.empty() ? model.model.source() : model.path;
  j["k"] = gains.k;
  j["k_prime"] = gains.kPrime;
  j["k_v"] = r.kV;
  j["max_real_attitude_elastic"] = r.maxRealAttitudeElastic;
  j["max_real_trajectory"] = r.maxRealTrajectory;
  j["max_real_all"] = r.maxRealAll;
  j["trajectory_feedback_norm"] = r.trajectoryFeedbackNorm;
  j["damping_sym_min_eig"] = r.dampingSymMinEig;
  j["damping_sym_max_eig"] = r.dampingSymMaxEig;
  j["damping_skew_norm"] = r.dampingSkewNorm;
  j["stiffness_sym_min_eig"] = r.stiffnessSymMinEig;
  j["stiffness_sym_max_eig"] = r.stiffnessSymMaxEig;
  j["damping_sym_min_eig_all"] = r.dampingSymMinEigAll;
  py::dict hub;
  hub["damping_sym_min_eig"] = r.hubDampingSymMinEig;
  hub["damping_sym_max_eig"] = r.hubDampingSymMaxEig;
  hub["damping_sym_min_eig_all"] = r.hubDampingSymMinEigAll;
  hub["eq28_split"] = splitDict(r.splitHub);
  j["hub_coordinates"] = hub;
  j["eq28_split_modal"] = splitDict(r.splitModal);
  if (eigenvalues) {
    std::vector<std::complex<double>> s(r.eigenvalues.data(),
                                        r.eigenvalues.data() + r.eigenvalues.size());
    std::sort(s.begin(), s.end(), [](auto a, auto b) {
      return a.real() != b.real() ? a.real() > b.real() : a.imag() > b.imag();
    });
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
