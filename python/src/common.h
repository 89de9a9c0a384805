#pragma once
// Shared helpers of the sailsim Python module (python/src/*.cpp).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "sail/modal_model/modal_model.h"
#include "sail/scenarios/scenario_config.h"

namespace sailpy {
namespace py = pybind11;

/// Runs \p f and turns C++ exceptions into the Python ones the API promises: bad content
/// (std::invalid_argument) -> ValueError, I/O problems (std::runtime_error from readers and
/// writers) -> OSError; the message is the C++ one, which is what the CLIs print.
template <class F>
auto translateErrors(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const py::error_already_set&) {
    throw;
  } catch (const std::invalid_argument& e) {
    throw py::value_error(e.what());
  } catch (const std::runtime_error& e) {
    PyErr_SetString(PyExc_OSError, e.what());
    throw py::error_already_set();
  }
}

/// Raises OSError(ENOENT, "<path>: <what>") unless \p path is a readable file.
void requireReadableFile(const std::string& path, const std::string& what);

/// A read-only NumPy view of \p n doubles (or ints) owned by \p owner (kept alive by the
/// array): no copy.
template <class T>
py::array readonlyView(const T* data, std::vector<py::ssize_t> shape,
                       std::vector<py::ssize_t> stridesBytes, py::handle owner) {
  py::array a(py::dtype::of<T>(), std::move(shape), std::move(stridesBytes), data, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

/// Read-only view of an Eigen matrix (any storage order) owned by \p owner.
template <class M>
py::array matrixView(const M& m, py::handle owner) {
  using T = typename M::Scalar;
  const py::ssize_t s = sizeof(T);
  return readonlyView<T>(m.data(), {m.rows(), m.cols()}, {m.rowStride() * s, m.colStride() * s},
                         owner);
}
template <class V>
py::array vectorView(const V& v, py::handle owner) {
  using T = typename V::Scalar;
  return readonlyView<T>(v.data(), {v.size()},
                         {static_cast<py::ssize_t>(sizeof(T) * v.innerStride())}, owner);
}

/// The model as held by Python objects (shared, immutable).
struct PyModel {
  sail::ModalModel model;
  std::string path;  ///< file it was read from or written to ("" if none)
};

/// A validated scenario plus what is needed to re-derive it with other overrides.
struct PyScenario {
  sail::ScenarioConfig config;
  std::string yamlText;    ///< the YAML it was parsed from
  std::string sourceName;  ///< file name or "<dict>"
  std::string baseDir;     ///< for relative paths
  std::vector<sail::Override> overrides;
};

/// Python value -> the YAML text of a `--set key=value` override (str as is, like the CLI;
/// everything else through json.dumps, which is valid YAML).
std::string overrideValueText(py::handle value);
std::vector<sail::Override> overridesFromDict(py::object overrides);

void bindModels(py::module_& m);
void bindScenario(py::module_& m);
void bindAnalyze(py::module_& m);
void bindController(py::module_& m);
void bindSimulation(py::module_& m);

}  // namespace sailpy
