# hdf5 component: library sail::hdf5_util, the HDF5 helpers shared by the model file
# (modal_model) and the state history (render): fixed-length strings, scoped error capture,
# in-memory files (sail/hdf5/hdf5_util.h). Whole files reach the disk through
# sail::writeFileAtomically (sail::common), like every other file the project publishes.
sail_add_library(NAME hdf5_util NO_FORMER_INCLUDE_PATHS
  SOURCES src/hdf5_util.cpp
  PUBLIC_DEPS sail_hdf5
  PRIVATE_DEPS sail::common)
