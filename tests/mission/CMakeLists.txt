# Tests of mission/: orbits against Kepler's invariants and closed forms, the minimum-time
# transfer against the published answer and an independent direct method (NLopt).
sail_add_test(NAME test_orbit SOURCES test_orbit.cpp DEPS sail::mission LABELS unit)
sail_add_test(NAME test_min_time_transfer SOURCES test_min_time_transfer.cpp
  DEPS sail::mission NLopt::nlopt_cxx LABELS unit)
add_test(NAME sail_transfer_cli
  COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:sail_transfer>
          -DDIR=${PROJECT_BINARY_DIR}/tests/scratch/sail_transfer_cli
          -P ${CMAKE_CURRENT_SOURCE_DIR}/run_sail_transfer.cmake)
set_tests_properties(sail_transfer_cli PROPERTIES LABELS "cli")
