cmake_minimum_required(VERSION 3.22)
project(sailsim VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Flexible solar sails with tip vanes on Simbody")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)

option(SAIL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SAIL_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SAIL_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(SAIL_FUZZ "Build the libFuzzer harnesses in fuzz/ (clang only; implies SAIL_SANITIZE)" OFF)
if(SAIL_FUZZ)
  set(SAIL_SANITIZE ON CACHE BOOL "" FORCE)
endif()
# The Python module `sailsim` (python/, docs/python.md): ON when pybind11 and a Python with its
# headers are found (Debian: pybind11-dev, python3-dev); OFF skips it and its tests.
option(SAIL_BUILD_PYTHON "Build the pybind11 Python module sailsim (needs pybind11)" ON)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(SailDependencies)   # find_package calls and the sail_simbody_deps workaround target
include(SailTargets)        # sail_add_library(), warning flags, sanitizers

add_subdirectory(common)
add_subdirectory(hdf5)
add_subdirectory(geometry)
add_subdirectory(mission)
add_subdirectory(modal_model)
add_subdirectory(fem_export)
add_subdirectory(simbody_sail)
add_subdirectory(controllers)
add_subdirectory(render)
add_subdirectory(scenarios)
add_subdirectory(studies)
if(SAIL_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(SAIL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SAIL_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(SAIL_FUZZ)
  add_subdirectory(fuzz)
endif()

include(SailInstall)
