// sailsim.Scenario: scenario files (docs/scenarios.md), validated exactly as sail_run does.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common.h"
#include "sail/common/errors.h"

namespace sailpy {
namespace {

constexpr double kDeg = sail::kRadToDeg;

PyScenario parse(std::string text, std::string source, std::string baseDir,
                 std::vector<sail::Override> overrides) {
  PyScenario s;
  s.config = translateErrors([&] { return sail::parseScenario(text, source, baseDir, overrides); });
  s.config.sourceFile = source;
  s.yamlText = std::move(text);
  s.sourceName = std::move(source);
  s.baseDir = std::move(baseDir);
  s.overrides = std::move(overrides);
  return s;
}

PyScenario loadScenario(py::object pathObj, py::object overrides) {
  const std::string path =
      py::str(py::module_::import("os").attr("fspath")(pathObj)).cast<std::string>();
  requireReadableFile(path, "cannot open scenario file");
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string dir = std::filesystem::path(path).parent_path().string();
  return parse(ss.str(), path, dir.empty() ? "." : dir, overridesFromDict(overrides));
}

PyScenario fromDict(py::dict d, py::object overrides, py::object baseDir) {
  const std::string text = py::module_::import("json").attr("dumps")(d).cast<std::string>();
  std::string dir =
      baseDir.is_none()
          ? py::module_::import("os").attr("getcwd")().cast<std::string>()
          : py::str(py::module_::import("os").attr("fspath")(baseDir)).cast<std::string>();
  return parse(text, "<dict>", dir, overridesFromDict(overrides));
}

py::tuple vec3(const Eigen::Vector3d& v, double scale = 1.0) {
  return py::make_tuple(v[0] * scale, v[1] * scale, v[2] * scale);
}

}  // namespace

// The docstring of Scenario.integrator, from the one table of integrator names.
static const std::string& integratorDoc() {
  static const std::string doc = [] {
    std::string d = "simulation.integrator (";
    for (const auto& n : sail::integratorNames()) d += (d.back() == '(' ? "" : ", ") + n;
    return d +
           ", or 'default' when the scenario does not give it: rk3 for a run controlled "
           "at 5 Hz or faster, rk_merson otherwise).";
  }();
  return doc;
}

void bindScenario(py::module_& m) {
  py::class_<PyScenario> c(m, "Scenario",
                           R"(A validated scenario (the YAML files of sail_run, docs/scenarios.md).

Build one with Scenario.load(path, overrides={...}) or Scenario.from_dict({...}); overrides are
sail_run's `--set key=value` pairs as a dict ({"gains.k": 3.0, "simulation.duration_s": 200}),
applied before validation. Bad input raises ValueError with sail_run's message (file, key,
value, valid range); an unreadable file raises OSError. Read-only: derive variants with
with_overrides().)");
  c.def_static("load", &loadScenario, py::arg("path"), py::arg("overrides") = py::none(),
               "Loads, overrides and validates a scenario file; relative paths in it are resolved "
               "against the file's folder.");
  c.def_static("from_dict", &fromDict, py::arg("d"), py::arg("overrides") = py::none(),
               py::arg("base_dir") = py::none(),
               "The same from a dict with the file's keys; relative paths are resolved against "
               "base_dir (default: the current folder). Messages name the source '<dict>'.");
  c.def(
      "with_overrides",
      [](const PyScenario& s, py::object overrides) {
        std::vector<sail::Override> ov = s.overrides;
        for (auto& o : overridesFromDict(overrides)) ov.push_back(o);
        return parse(s.yamlText, s.sourceName, s.baseDir, ov);
      },
      py::arg("overrides"),
      "A new Scenario: this one's source with more overrides (later ones win).");
  c.def_property_readonly(
      "source", [](const PyScenario& s) { return s.sourceName; },
      "Scenario file name, or '<dict>'.");
  c.def_property_readonly(
      "overrides",
      [](const PyScenario& s) {
        py::dict d;
        for (const auto& o : s.overrides) d[py::str(o.first)] = o.second;
        return d;
      },
      "The overrides applied, as key -> YAML text.");
  c.def_property_readonly(
      "yaml", [](const PyScenario& s) { return s.yamlText; },
      "The text it was parsed from (before overrides).");
  c.def_property_readonly("name", [](const PyScenario& s) { return s.config.name; });
  c.def_property_readonly(
      "model_file", [](const PyScenario& s) { return s.config.modelFile; },
      "model.file (resolved), or '' when model.sail is used.");
  c.def_property_readonly(
      "sail_file", [](const PyScenario& s) { return s.config.sailFile; },
      "model.sail (resolved), or ''.");
  c.def_property_readonly(
      "modes", [](const PyScenario& s) { return s.config.modes; },
      "Elastic modes kept in the simulation.");
  c.def_property_readonly(
      "controllers",
      [](const PyScenario& s) {
        std::vector<std::string> names;
        for (const auto& rc : s.config.controllers) names.push_back(sail::toString(rc));
        return names;
      },
      "Controller names, one run each (attitude, av1, av2, none).");
  c.def_property_readonly(
      "k", [](const PyScenario& s) { return s.config.k; }, "[N m] gain k.");
  c.def_property_readonly(
      "k_prime", [](const PyScenario& s) { return s.config.kPrime; }, "[N m s/rad] gain k'.");
  c.def_property_readonly(
      "k_v", [](const PyScenario& s) { return s.config.kV; },
      "[N s/m] gain k_v (< 0: automatic, k'/(2 L_b^2)).");
  c.def_property_readonly(
      "control_rate_hz", [](const PyScenario& s) { return s.config.controlRateHz; },
      "[Hz] sample-and-hold rate of the controller.");
  c.def_property_readonly(
      "duration", [](const PyScenario& s) { return s.config.duration; }, "[s] simulated duration.");
  c.def_property_readonly(
      "output_interval", [](const PyScenario& s) { return s.config.outputInterval; },
      "[s] sample interval of the time series.");
  c.def_property_readonly(
      "integrator", [](const PyScenario& s) { return sail::integratorSetting(s.config); },
      integratorDoc().c_str());
  c.def_property_readonly(
      "accuracy", [](const PyScenario& s) { return s.config.accuracy; },
      "[-] integrator relative accuracy.");
  c.def_property_readonly(
      "pressure", [](const PyScenario& s) { return s.config.pressure; }, "[Pa] solar pressure P.");
  c.def_property_readonly(
      "sun_direction_I", [](const PyScenario& s) { return vec3(s.config.sunDirection_I); },
      "Sun unit vector in I.");
  c.def_property_readonly(
      "initial_euler_deg", [](const PyScenario& s) { return vec3(s.config.initialEuler, kDeg); },
      "[deg] initial body-fixed x1-x2-x3 Euler angles.");
  c.def_property_readonly(
      "target_euler_deg", [](const PyScenario& s) { return vec3(s.config.targetEuler, kDeg); },
      "[deg] target body-fixed x1-x2-x3 Euler angles.");
  c.def("__repr__", [](const PyScenario& s) {
    return "<sailsim.Scenario '" + s.config.name + "' from " + s.sourceName + ", " +
           std::to_string(s.config.modes) + " modes, " + sail::formatNumber(s.config.duration) +
           " s>";
  });
}

}  // namespace sailpy
