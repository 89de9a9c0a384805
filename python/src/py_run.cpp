// sailsim runs: the scenario runner of sail_run, driven from Python (python/sailsim/__init__.py
// wraps it and reads the run folder back).
#include "common.h"

#include "sail/control.h"
#include "sail/scenario_runner.h"

namespace sailpy {
namespace {

// One run of a built-in controller into outDir/<controller>/ (the files sail_run writes).
// Returns the run's status and reason.
py::tuple runBuiltin(const PyScenario& s, const std::string& controller, const std::string& outDir,
                     py::object model, py::object plots, py::object writeStates) {
  if (controller != "none")
    translateErrors([&] { return sail::parseControllerType(controller); });
  sail::ScenarioConfig c = s.config;
  c.controllers = {controller};
  if (!plots.is_none()) c.plots = plots.cast<bool>();
  if (!writeStates.is_none()) c.writeStates = writeStates.cast<bool>();
  if (!model.is_none()) {
    const PyModel& m = model.cast<const PyModel&>();
    if (m.path.empty())
      throw py::value_error("run: the model has no file (save it first with Model.save(path))");
    c.modelFile = m.path;
    c.sailFile.clear();
  }
  std::vector<sail::RunSummary> r = translateErrors([&] {
    py::gil_scoped_release nogil;
    return sail::runScenario(c, outDir);
  });
  if (r.empty()) return py::make_tuple("interrupted", "interrupted before the run started", "");
  return py::make_tuple(r[0].status, r[0].reason, r[0].outDir);
}

}  // namespace

void bindRun(py::module_& m) {
  m.def("_run_builtin", &runBuiltin, py::arg("scenario"), py::arg("controller"), py::arg("out"),
        py::arg("model") = py::none(), py::arg("plots") = py::none(), py::arg("states") = py::none());
}

}  // namespace sailpy
