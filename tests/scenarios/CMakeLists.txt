# Tests of scenarios/: one file per unit (see tests/CMakeLists.txt for sail_add_test).
sail_add_test(NAME test_scenario_config SOURCES test_scenario_config.cpp test_run_output.cpp
  DEPS sail::scenario_config LABELS unit)
