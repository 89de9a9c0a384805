find_package(GTest 1.12 REQUIRED CONFIG)
include(GoogleTest)

# Everything the tests labelled "unit" need, and nothing else: CI builds only this target
# under the sanitizers (.ci/run).
add_custom_target(sail_unit_tests)

# sail_add_test(NAME <name> SOURCES ... DEPS ...): one GoogleTest executable, registered with
# ctest test by test. Test data written by tests goes to the build tree.
function(sail_add_test)
  cmake_parse_arguments(A "" "NAME" "SOURCES;DEPS;LABELS;ENVIRONMENT" ${ARGN})
  add_executable(${A_NAME} ${A_SOURCES})
  target_link_libraries(${A_NAME} PRIVATE ${A_DEPS} GTest::gtest_main sail_warnings)
  # sail_test_scratch.h (tests/) and support/ (scratch_dir.h, tmpfs_mount.h): per-test
  # scratch folders in the build tree, small disks for full-disk tests.
  target_include_directories(${A_NAME} PRIVATE ${PROJECT_SOURCE_DIR}/tests
    ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(${A_NAME} PRIVATE
    SAIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SAIL_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set_target_properties(${A_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  if("unit" IN_LIST A_LABELS)
    add_dependencies(sail_unit_tests ${A_NAME})
  endif()
  set(_props LABELS "${A_LABELS}")
  if(A_ENVIRONMENT)
    list(APPEND _props ENVIRONMENT "${A_ENVIRONMENT}")
  endif()
  gtest_discover_tests(${A_NAME} DISCOVERY_TIMEOUT 120
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/tests PROPERTIES ${_props})
endfunction()

# A regular file to point TMPDIR at (sail_add_test ENVIRONMENT): a test that writes to the
# shared system temporary folder instead of its own build-tree folder then fails
# (std::filesystem::temp_directory_path throws for a non-directory).
set(SAIL_TEST_NO_TMPDIR ${PROJECT_BINARY_DIR}/tests/TMPDIR_is_not_a_directory)
file(WRITE ${SAIL_TEST_NO_TMPDIR} "tests write into their own build-tree folder, not TMPDIR\n")

add_subdirectory(toolchain)
add_subdirectory(common)
add_subdirectory(geometry)
add_subdirectory(modal_model)
add_subdirectory(fem_export)
add_subdirectory(simbody_sail)
add_subdirectory(controllers)
add_subdirectory(render)
add_subdirectory(scenarios)
add_subdirectory(studies)
add_subdirectory(downstream)
# The unit-labelled CLI tests run these programs (tests/fem_export/CMakeLists.txt).
add_dependencies(sail_unit_tests fem_export)
foreach(_tool fem_import fem_compare)
  if(TARGET ${_tool})
    add_dependencies(sail_unit_tests ${_tool})
  endif()
endforeach()
