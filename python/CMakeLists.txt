# python/: the pybind11 module `sailsim` (docs/python.md).
#
# Built into build/python/sailsim/ (the compiled part _sailsim plus the pure-Python files), so
# `PYTHONPATH=build/python /usr/bin/python3 -c "import sailsim"` works from the build tree;
# `cmake --install` puts the package into <prefix>/${SAIL_PYTHON_INSTALL_DIR}.
#
# Interpreter: Debian's /usr/bin/python3 by default (its numpy, scipy, h5py, pytest are the
# Debian packages the module and its tests use; a `python3` earlier on the PATH may be another
# interpreter without them). Pass -DPython_EXECUTABLE=... to choose another one.
if(SAIL_SANITIZE)
  # An ASan-instrumented extension cannot be imported by an uninstrumented interpreter (the
  # sanitizer runtime must be loaded first), so the sanitizer build skips the module.
  message(STATUS "sailsim Python module: off (SAIL_SANITIZE)")
  return()
endif()
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3.9 COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT pybind11_FOUND OR NOT Python_FOUND)
  message(STATUS "sailsim Python module: off (pybind11 or Python headers not found; "
                 "Debian: apt-get install pybind11-dev python3-dev)")
  return()
endif()
message(STATUS "sailsim Python module: on (pybind11 ${pybind11_VERSION}, ${Python_EXECUTABLE})")

# Where `cmake --install` puts the package, relative to the prefix: the interpreter's
# posix_prefix platlib, e.g. lib/python3.11/site-packages.
if(NOT DEFINED SAIL_PYTHON_INSTALL_DIR)
  execute_process(
    COMMAND ${Python_EXECUTABLE} -c
      "import sysconfig; print(sysconfig.get_path('platlib', 'posix_prefix', vars={'base': '', 'platbase': ''}).lstrip('/'))"
    OUTPUT_VARIABLE _sail_py_dir OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(SAIL_PYTHON_INSTALL_DIR "${_sail_py_dir}" CACHE STRING
      "Install folder of the sailsim Python package, relative to CMAKE_INSTALL_PREFIX")
endif()

set(SAIL_PYTHON_BUILD_DIR ${PROJECT_BINARY_DIR}/python)
pybind11_add_module(_sailsim NO_EXTRAS  # no LTO: links stay quick on the shared 2 cores
  src/module.cpp
  src/py_models.cpp
  src/py_scenario.cpp
  src/py_analyze.cpp
  src/py_controller.cpp
  src/py_simulation.cpp)
target_link_libraries(_sailsim PRIVATE
  sail::fem_export sail::modal_model sail::controllers_core sail::controllers sail::scenarios
  sail::scenario_config sail::simbody_sail sail_simbody_deps nlohmann_json::nlohmann_json
  sail_warnings)
set_target_properties(_sailsim PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${SAIL_PYTHON_BUILD_DIR}/sailsim
  CXX_VISIBILITY_PRESET hidden)
# Simbody headers are included (py_run.cpp): sail_simbody_deps adds -UNDEBUG (README, "Build, test, install").

# The pure-Python part, copied beside the compiled module.
set(_sail_py_sources __init__.py results.py)
set(_sail_py_outputs "")
foreach(f ${_sail_py_sources})
  add_custom_command(OUTPUT ${SAIL_PYTHON_BUILD_DIR}/sailsim/${f}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/sailsim/${f}
            ${SAIL_PYTHON_BUILD_DIR}/sailsim/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sailsim/${f})
  list(APPEND _sail_py_outputs ${SAIL_PYTHON_BUILD_DIR}/sailsim/${f})
endforeach()
add_custom_target(sailsim_python ALL DEPENDS ${_sail_py_outputs})
add_dependencies(_sailsim sailsim_python)

install(TARGETS _sailsim LIBRARY DESTINATION ${SAIL_PYTHON_INSTALL_DIR}/sailsim COMPONENT python)
foreach(f ${_sail_py_sources})
  install(FILES sailsim/${f} DESTINATION ${SAIL_PYTHON_INSTALL_DIR}/sailsim COMPONENT python)
endforeach()

# Tests: pytest under ctest, one ctest test per file, each with its own scratch folder.
if(SAIL_BUILD_TESTS)
  enable_testing()
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import pytest"
                  RESULT_VARIABLE _sail_no_pytest OUTPUT_QUIET ERROR_QUIET)
  if(_sail_no_pytest)
    message(STATUS "sailsim Python tests: off (pytest missing; Debian: python3-pytest)")
    return()
  endif()
  set(_sail_py_model ${PROJECT_BINARY_DIR}/tests/scenario_paper_30.h5)  # scenarios fixture
  file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/tests/scratch)  # pytest creates --basetemp in it
  foreach(name models scenario analyze run simulation controller checkpoint install interop)
    set(test py.${name})
    set(scratch ${PROJECT_BINARY_DIR}/tests/scratch/${test})
    add_test(NAME ${test}
      COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider --basetemp=${scratch}
              ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_${name}.py
      WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
    set_tests_properties(${test} PROPERTIES
      ENVIRONMENT "PYTHONPATH=${SAIL_PYTHON_BUILD_DIR};SAIL_BIN_DIR=${PROJECT_BINARY_DIR}/bin;SAIL_SOURCE_DIR=${PROJECT_SOURCE_DIR};SAIL_BUILD_DIR=${PROJECT_BINARY_DIR};SAIL_TEST_MODEL=${_sail_py_model};SAIL_PYTHON_INSTALL_DIR=${SAIL_PYTHON_INSTALL_DIR}"
      LABELS "python" TIMEOUT 600)
  endforeach()
  # These run the real 150 m sail from the scenarios fixture's 30-mode model.
  set_tests_properties(py.analyze py.run py.simulation py.controller py.checkpoint py.interop PROPERTIES
    FIXTURES_REQUIRED scenario_model LABELS "python;integration")
endif()
