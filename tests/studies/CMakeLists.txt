# Tests of studies/ (sail_sweep). Unit tests run without simulations; the CLI tests run small
# studies on the real sail (coarse mesh, 6 modes, 100 s); the Slurm test needs a local cluster.
sail_add_test(NAME test_study_unit SOURCES test_study_unit.cpp
  DEPS sail::studies sail::scenario_config nlohmann_json::nlohmann_json LABELS unit)
# The third fault campaign's study cases (issue 27): study files, plan sizes, names, the
# folder lock, model and sail files in the fingerprint, running markers, unreadable results.
sail_add_test(NAME test_study_faults SOURCES test_study_faults.cpp
  DEPS sail::studies sail::scenario_config nlohmann_json::nlohmann_json LABELS unit)

foreach(t test_study_cli test_study_faults_cli test_study_slurm)
  add_executable(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main sail_warnings)
  target_compile_definitions(${t} PRIVATE SAIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             SAIL_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_dependencies(${t} sail_sweep sail_run fem_export)
  set_target_properties(${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
endforeach()
gtest_discover_tests(test_study_cli DISCOVERY_TIMEOUT 120 TEST_PREFIX "studies."
  WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/tests PROPERTIES LABELS integration TIMEOUT 600)
gtest_discover_tests(test_study_faults_cli DISCOVERY_TIMEOUT 120 TEST_PREFIX "studies."
  WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/tests PROPERTIES LABELS integration TIMEOUT 900)
add_test(NAME studies.slurm COMMAND test_study_slurm WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
set_tests_properties(studies.slurm PROPERTIES LABELS "integration;slurm" TIMEOUT 900)
set_tests_properties(studies.slurm PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")

# sail_sweep on a full disk (issue 27 items 16, 19): small tmpfs mounts (skipped when not root).
add_executable(test_study_output_faults test_study_output_faults.cpp)
target_link_libraries(test_study_output_faults PRIVATE nlohmann_json::nlohmann_json
                      GTest::gtest_main sail_warnings)
target_include_directories(test_study_output_faults PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(test_study_output_faults PRIVATE SAIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           SAIL_BINARY_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(test_study_output_faults sail_sweep sail_run fem_export)
set_target_properties(test_study_output_faults PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
gtest_discover_tests(test_study_output_faults DISCOVERY_TIMEOUT 120 TEST_PREFIX "studies."
  WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/tests PROPERTIES LABELS integration TIMEOUT 900)
