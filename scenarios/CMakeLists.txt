# scenarios: scenario files, the runner that wires model + plugin + controllers + render, and
# the executables of the shipped studies.
sail_add_library(NAME scenario_config
  SOURCES src/scenario_config.cpp src/run_output.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS yaml-cpp)
