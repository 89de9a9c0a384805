# Tests of render/: one file per unit (see tests/CMakeLists.txt for sail_add_test).
sail_add_test(NAME test_render_state_history SOURCES test_state_history.cpp
  DEPS sail::render sail_hdf5 LABELS unit)
sail_add_test(NAME test_render_renderer SOURCES test_renderer.cpp
  DEPS sail::render LABELS unit)
