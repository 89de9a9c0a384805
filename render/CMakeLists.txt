# render component: library sail::render (see cmake/SailTargets.cmake) and the sail_render CLI.
sail_add_library(NAME render
  SOURCES
    src/state_history.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS sail_hdf5)
