# Tests of render/: one file per unit (see tests/CMakeLists.txt for sail_add_test).
sail_add_test(NAME test_render_state_history SOURCES test_state_history.cpp
  DEPS sail::render sail_hdf5 LABELS unit)
sail_add_test(NAME test_render_renderer SOURCES test_renderer.cpp
  DEPS sail::render LABELS unit)
sail_add_test(NAME test_render_frame_reporter SOURCES test_frame_reporter.cpp
  DEPS sail::render LABELS unit)
# The sail tests also run the CLI binary (build/bin/sail_render).
sail_add_test(NAME test_render_sail_view SOURCES test_sail_view.cpp
  DEPS sail::render LABELS unit)
add_dependencies(test_render_sail_view sail_render_cli)
# sail_render's refusals (issue 10 item 13), in their own file and scratch folders.
sail_add_test(NAME test_render_cli_checks SOURCES test_render_cli_checks.cpp
  DEPS sail::render LABELS unit)
add_dependencies(test_render_cli_checks sail_render_cli)
