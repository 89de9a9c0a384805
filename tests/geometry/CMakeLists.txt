# Tests of geometry/ (see tests/CMakeLists.txt for sail_add_test). They link sail::geometry
# only: the geometry core needs no Simbody, no HDF5 and no model file.
sail_add_test(NAME test_frames SOURCES test_frames.cpp DEPS sail::geometry GTest::gmock
  LABELS unit)
sail_add_test(NAME test_optics SOURCES test_optics.cpp DEPS sail::geometry LABELS unit)
