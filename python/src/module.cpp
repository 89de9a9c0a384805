// The compiled part of the sailsim package (python/sailsim/__init__.py re-exports it).
#include <cerrno>
#include <cstring>
#include <fstream>

#include "common.h"
#include "sail/common/version.h"

namespace sailpy {

void requireReadableFile(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno ? errno : ENOENT;
    py::object exc =
        py::module_::import("builtins")
            .attr("OSError")(err, path + ": " + what + " (" + std::strerror(err) + ")");
    PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(exc.ptr())), exc.ptr());
    throw py::error_already_set();
  }
}

std::string overrideValueText(py::handle value) {
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  return py::module_::import("json").attr("dumps")(value).cast<std::string>();
}

std::vector<sail::Override> overridesFromDict(py::object overrides) {
  std::vector<sail::Override> out;
  if (overrides.is_none()) return out;
  for (auto item : py::cast<py::dict>(overrides))
    out.emplace_back(py::str(item.first).cast<std::string>(), overrideValueText(item.second));
  return out;
}

}  // namespace sailpy

PYBIND11_MODULE(_sailsim, m) {
  m.doc() =
      "sailsim: flexible solar sail with tip vanes on Simbody (compiled part; see docs/python.md)";
  sailpy::bindModels(m);
  sailpy::bindScenario(m);
  sailpy::bindAnalyze(m);
  sailpy::bindController(m);
  sailpy::bindSimulation(m);
  m.attr("__version__") = sail::projectVersion();
  m.attr("git_revision") = sail::gitRevision();
}
