find_package(GTest 1.12 REQUIRED CONFIG)
include(GoogleTest)

# sail_add_test(NAME <name> SOURCES ... DEPS ...): one GoogleTest executable, registered with
# ctest test by test. Test data written by tests goes to the build tree.
function(sail_add_test)
  cmake_parse_arguments(A "" "NAME" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${A_NAME} ${A_SOURCES})
  target_link_libraries(${A_NAME} PRIVATE ${A_DEPS} GTest::gtest_main sail_warnings)
  target_compile_definitions(${A_NAME} PRIVATE
    SAIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SAIL_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set_target_properties(${A_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  gtest_discover_tests(${A_NAME} DISCOVERY_TIMEOUT 120
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/tests PROPERTIES LABELS "${A_LABELS}")
endfunction()

add_subdirectory(toolchain)
add_subdirectory(modal_model)
add_subdirectory(fem_export)
add_subdirectory(simbody_sail)
add_subdirectory(controllers)
add_subdirectory(render)
add_subdirectory(scenarios)
add_subdirectory(studies)
add_subdirectory(downstream)
