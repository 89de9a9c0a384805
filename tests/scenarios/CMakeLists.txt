# Tests of scenarios/: one file per unit (see tests/CMakeLists.txt for sail_add_test).
sail_add_test(NAME test_scenario_config SOURCES test_scenario_config.cpp test_run_output.cpp test_run_figures.cpp
  DEPS sail::scenario_config LABELS unit ENVIRONMENT TMPDIR=${SAIL_TEST_NO_TMPDIR})

# End-to-end runs need the real paper sail: the fixture exports it with 30 modes.
add_test(NAME scenarios.export_model
  COMMAND fem_export --sail ${PROJECT_SOURCE_DIR}/fem_export/sails/paper_150m.yaml --modes 30
          --out ${PROJECT_BINARY_DIR}/tests/scenario_paper_30.h5)
set_tests_properties(scenarios.export_model PROPERTIES FIXTURES_SETUP scenario_model
                     LABELS integration)
add_executable(test_scenario_run test_scenario_run.cpp)
target_link_libraries(test_scenario_run PRIVATE sail::scenarios sail::modal_model sail::render
                      nlohmann_json::nlohmann_json GTest::gtest_main sail_warnings)
target_compile_definitions(test_scenario_run PRIVATE SAIL_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_include_directories(test_scenario_run PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_dependencies(test_scenario_run sail_run paper_maneuver fem_export sail_render_cli)
set_target_properties(test_scenario_run PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
add_test(NAME scenarios.run COMMAND test_scenario_run WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
set_tests_properties(scenarios.run PROPERTIES FIXTURES_REQUIRED scenario_model
                     LABELS integration TIMEOUT 600)

add_executable(test_simulation test_simulation.cpp)
target_link_libraries(test_simulation PRIVATE sail::scenarios sail::modal_model GTest::gtest_main
                      sail_warnings)
target_compile_definitions(test_simulation PRIVATE SAIL_BINARY_DIR="${PROJECT_BINARY_DIR}")
set_target_properties(test_simulation PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
add_test(NAME scenarios.simulation COMMAND test_simulation WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
set_tests_properties(scenarios.simulation PROPERTIES FIXTURES_REQUIRED scenario_model
                     LABELS integration TIMEOUT 300)

# Fault tests (issue 10): a small sail exported by a fixture, plus the paper sail.
add_test(NAME scenarios.export_small_model
  COMMAND fem_export --sail ${CMAKE_CURRENT_SOURCE_DIR}/data/s6.yaml --modes 20
          --out ${PROJECT_BINARY_DIR}/tests/scenario_small_20.h5)
set_tests_properties(scenarios.export_small_model PROPERTIES FIXTURES_SETUP scenario_small_model
                     LABELS integration)
add_executable(test_run_faults test_run_faults.cpp)
target_link_libraries(test_run_faults PRIVATE sail::scenarios sail::modal_model sail::render
                      nlohmann_json::nlohmann_json GTest::gmock GTest::gtest_main sail_warnings)
target_compile_definitions(test_run_faults PRIVATE SAIL_BINARY_DIR="${PROJECT_BINARY_DIR}"
                           SAIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_run_faults sail_run fem_export)
set_target_properties(test_run_faults PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
add_test(NAME scenarios.run_faults COMMAND test_run_faults WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
set_tests_properties(scenarios.run_faults PROPERTIES
                     FIXTURES_REQUIRED "scenario_model;scenario_small_model"
                     LABELS integration TIMEOUT 600)

# summary.json's mode_convergence: a small sail's convergence study gives the model file, a 2 s
# run of it records the verdict on its modes (in-process, about a second).
sail_add_test(NAME test_mode_convergence_summary SOURCES test_mode_convergence_summary.cpp
  DEPS sail::scenarios sail::fem_export nlohmann_json::nlohmann_json LABELS unit)

# The summary metrics on synthetic samples (no model, no run).
sail_add_test(NAME test_run_metrics SOURCES test_run_metrics.cpp DEPS sail::scenarios LABELS unit)

# Signals and interrupts at set simulated times (real sail_run child processes).
add_executable(test_signals test_signals.cpp)
target_link_libraries(test_signals PRIVATE sail::scenarios sail::render nlohmann_json::nlohmann_json
                      GTest::gtest_main sail_warnings)
target_include_directories(test_signals PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(test_signals PRIVATE SAIL_BINARY_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(test_signals sail_run)
set_target_properties(test_signals PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
gtest_discover_tests(test_signals DISCOVERY_TIMEOUT 120 WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/tests
  PROPERTIES FIXTURES_REQUIRED scenario_model LABELS integration TIMEOUT 900)

# Checkpoint and resume (docs/checkpoints.md): State round trip, resumed runs identical to
# uninterrupted ones, refusals (damaged checkpoints, another run's checkpoint, also through
# sail_run); in-process runs on the paper sail (6 modes, 20 s).
add_executable(test_checkpoint test_checkpoint.cpp)
target_link_libraries(test_checkpoint PRIVATE sail::scenarios sail::modal_model sail::render
                      nlohmann_json::nlohmann_json GTest::gmock GTest::gtest_main sail_warnings)
target_include_directories(test_checkpoint PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(test_checkpoint PRIVATE SAIL_BINARY_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(test_checkpoint sail_run)  # the refusals through sail_run (exit 2)
set_target_properties(test_checkpoint PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
gtest_discover_tests(test_checkpoint DISCOVERY_TIMEOUT 120 WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/tests
  PROPERTIES FIXTURES_REQUIRED scenario_model LABELS integration TIMEOUT 600)

# Videos and figures of a job (issue 27 items 14-17): failed, interrupted, oddly named, on a
# nearly full disk; renderers that must die with the job (real paper_maneuver, sail_run and
# sail_render processes).
add_executable(test_output_faults test_output_faults.cpp)
target_link_libraries(test_output_faults PRIVATE sail::render nlohmann_json::nlohmann_json
                      GTest::gmock GTest::gtest_main sail_warnings)
target_include_directories(test_output_faults PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(test_output_faults PRIVATE SAIL_BINARY_DIR="${PROJECT_BINARY_DIR}"
                           SAIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_output_faults sail_run paper_maneuver sail_render_cli fem_export
                 spillover_analysis sail_sweep)
set_target_properties(test_output_faults PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
gtest_discover_tests(test_output_faults DISCOVERY_TIMEOUT 120 WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/tests
  PROPERTIES FIXTURES_REQUIRED scenario_model LABELS integration TIMEOUT 900)

# The SciPy peer (benchmarks/peer/modal_sail_peer.py: the uncontrolled rigid + modal equations
# written again in NumPy, integrated by solve_ivp) against sail_run on the paper sail (30
# modes, 20 s, both at tight accuracy): attitude, body rate, eta, eta_dot, CM velocity.
# Skipped (77) without Debian's python3-scipy/python3-h5py; about 2 s.
find_program(SAIL_SYSTEM_PYTHON3_PEER python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(SAIL_SYSTEM_PYTHON3_PEER)
  add_test(NAME scenarios.scipy_peer
    COMMAND ${SAIL_SYSTEM_PYTHON3_PEER} ${PROJECT_SOURCE_DIR}/benchmarks/peer/modal_sail_peer.py
            ${PROJECT_BINARY_DIR}/tests/scenario_paper_30.h5 --modes 30 --duration 20
            --sail-run $<TARGET_FILE:sail_run> --out ${PROJECT_BINARY_DIR}/tests/scipy_peer_run
            --accuracy 1e-10 --check --tol-attitude 1e-9 --tol-rate 1e-8 --tol-modal 1e-6)
  set_tests_properties(scenarios.scipy_peer PROPERTIES FIXTURES_REQUIRED scenario_model
                       LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()

# The sampled-loop analysis against simulation (issue 25 item 1): spillover_analysis --min-rate
# and --discrete on the fixture's paper sail (20 modes), then sail_run holds at a rate the
# analysis calls unstable and at one it calls stable (elastic_energy_J grows / does not); the
# report's shape and figures; at 100 Hz the continuous analysis's eigenvalues (about 10 s).
add_executable(test_sampled_loop test_sampled_loop.cpp)
target_link_libraries(test_sampled_loop PRIVATE sail::common nlohmann_json::nlohmann_json
                      GTest::gtest_main sail_warnings)
target_include_directories(test_sampled_loop PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(test_sampled_loop PRIVATE SAIL_BINARY_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(test_sampled_loop sail_run spillover_analysis fem_export)
set_target_properties(test_sampled_loop PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
gtest_discover_tests(test_sampled_loop DISCOVERY_TIMEOUT 120 WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/tests
  PROPERTIES FIXTURES_REQUIRED scenario_model LABELS integration TIMEOUT 600)

# Faults (issue 25 item 2) in short runs of the paper sail: one per kind class.
add_executable(test_vane_faults test_vane_faults.cpp)
target_link_libraries(test_vane_faults PRIVATE sail::scenarios sail::modal_model GTest::gtest_main
                      sail_warnings)
target_compile_definitions(test_vane_faults PRIVATE SAIL_BINARY_DIR="${PROJECT_BINARY_DIR}")
set_target_properties(test_vane_faults PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
add_test(NAME scenarios.vane_faults COMMAND test_vane_faults WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
set_tests_properties(scenarios.vane_faults PROPERTIES FIXTURES_REQUIRED scenario_model
                     LABELS integration TIMEOUT 300)

# Heliocentric runs (orbit.*, steering.*) on the real sail: Kepler invariants, reduced gravity.
add_executable(test_heliocentric test_heliocentric.cpp)
target_link_libraries(test_heliocentric PRIVATE sail::scenarios sail::modal_model GTest::gtest_main
                      sail_warnings)
target_compile_definitions(test_heliocentric PRIVATE SAIL_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_include_directories(test_heliocentric PRIVATE ${PROJECT_SOURCE_DIR}/tests)
set_target_properties(test_heliocentric PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
gtest_discover_tests(test_heliocentric WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/tests
                     PROPERTIES FIXTURES_REQUIRED scenario_model LABELS integration)
