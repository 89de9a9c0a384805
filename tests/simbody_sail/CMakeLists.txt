# Tests of simbody_sail/: one file per unit (see tests/CMakeLists.txt for sail_add_test).
sail_add_test(NAME test_srp SOURCES test_srp.cpp DEPS sail::simbody_sail LABELS unit)
sail_add_test(NAME test_colormap SOURCES test_colormap.cpp DEPS sail::simbody_sail LABELS unit)
sail_add_test(NAME test_flexible_sail SOURCES test_flexible_sail.cpp
  DEPS sail::simbody_sail LABELS unit)
sail_add_test(NAME test_flexible_sail_dynamics SOURCES test_flexible_sail_dynamics.cpp
  DEPS sail::simbody_sail LABELS integration)

# Tests on the real paper sail: the model file is written into the build tree by a ctest
# fixture running fem_export (never committed); the FEM cross-check links sail::fem_export.
if(TARGET fem_export AND TARGET sail_fem_export)
  set(_paper_model ${CMAKE_CURRENT_BINARY_DIR}/paper_150m_100modes.h5)
  add_test(NAME simbody_sail.export_paper_model
    COMMAND fem_export --sail ${PROJECT_SOURCE_DIR}/fem_export/sails/paper_150m.yaml
            --modes 100 --out ${_paper_model} --table 0)
  set_tests_properties(simbody_sail.export_paper_model PROPERTIES
    FIXTURES_SETUP simbody_sail_paper_model LABELS integration)
  add_executable(test_paper_sail test_paper_sail.cpp)
  target_link_libraries(test_paper_sail PRIVATE sail::simbody_sail sail::fem_export GTest::gtest_main
    sail_warnings)
  target_compile_definitions(test_paper_sail PRIVATE SAIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SAIL_PAPER_MODEL_FILE="${_paper_model}")
  set_target_properties(test_paper_sail PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  gtest_discover_tests(test_paper_sail DISCOVERY_TIMEOUT 120
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/tests
    PROPERTIES LABELS integration FIXTURES_REQUIRED simbody_sail_paper_model)
endif()

# The documented usage example (docs/simbody_plugin.md), kept compiling as a test.
sail_add_test(NAME test_usage_example SOURCES test_usage_example.cpp usage_example.cpp
  DEPS sail::simbody_sail LABELS unit)
sail_add_test(NAME test_model_file_input SOURCES test_model_file_input.cpp
  DEPS sail::simbody_sail sail_hdf5 LABELS unit)
