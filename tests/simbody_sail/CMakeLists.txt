# Tests of simbody_sail/: one file per unit (see tests/CMakeLists.txt for sail_add_test).
sail_add_test(NAME test_srp SOURCES test_srp.cpp DEPS sail::simbody_sail LABELS unit)
sail_add_test(NAME test_colormap SOURCES test_colormap.cpp DEPS sail::simbody_sail LABELS unit)
sail_add_test(NAME test_flexible_sail SOURCES test_flexible_sail.cpp
  DEPS sail::simbody_sail LABELS unit)
