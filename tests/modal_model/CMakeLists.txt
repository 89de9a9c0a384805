# Tests of modal_model/: one file per unit (see tests/CMakeLists.txt for sail_add_test).
sail_add_test(NAME test_modal_model SOURCES test_modal_model.cpp
  DEPS sail::modal_model GTest::gmock LABELS unit)
sail_add_test(NAME test_modal_model_io SOURCES test_modal_model_io.cpp
  DEPS sail::modal_model sail_hdf5 GTest::gmock LABELS unit)

# The file as a Python user sees it (h5py): skipped (exit 77) when h5py is not installed.
# Debian's python3-h5py belongs to /usr/bin/python3, not to whatever python3 is on the PATH.
add_executable(write_sample_model write_sample_model.cpp)
target_link_libraries(write_sample_model PRIVATE sail::modal_model sail_warnings)
set_target_properties(write_sample_model PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
find_program(SAIL_SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(SAIL_SYSTEM_PYTHON3)
  add_test(NAME modal_model_h5py
    COMMAND ${SAIL_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_h5py.py
            $<TARGET_FILE:write_sample_model> ${PROJECT_BINARY_DIR}/tests/modal_model_sample.h5)
  set_tests_properties(modal_model_h5py PROPERTIES LABELS integration SKIP_RETURN_CODE 77)
endif()
