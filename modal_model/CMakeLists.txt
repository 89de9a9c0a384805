# modal_model component: library sail::modal_model (see cmake/SailTargets.cmake).
# The ModalModel type, its validation and its HDF5 file format (docs/modal_model.md).
# No Simbody here: fem_export uses this library without the plugin.
sail_add_library(NAME modal_model
  SOURCES src/modal_model.cpp src/modal_model_io.cpp src/hdf5_util.cpp
  PUBLIC_DEPS Eigen3::Eigen sail::common
  PRIVATE_DEPS sail_hdf5)
