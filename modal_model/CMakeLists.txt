# modal_model component: library sail::modal_model (see cmake/SailTargets.cmake).
# The ModalModel type, its validation and its HDF5 file format (docs/modal_model.md).
# No Simbody here: fem_export uses this library without the plugin. The vane-force layout
# (kNumVanes, kLateralColumns, ...) and R (Eq. 19) come from sail::geometry.
sail_add_library(NAME modal_model
  SOURCES src/modal_model.cpp src/modal_model_io.cpp
  PUBLIC_DEPS Eigen3::Eigen sail::geometry sail::common
  PRIVATE_DEPS sail::hdf5_util)
