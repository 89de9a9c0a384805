# Tests of fem_export/: one file per unit (see tests/CMakeLists.txt for sail_add_test).
sail_add_test(NAME test_sail_description SOURCES test_sail_description.cpp DEPS sail::fem LABELS unit)
sail_add_test(NAME test_fem_elements SOURCES test_fem_elements.cpp DEPS sail::fem LABELS unit)
sail_add_test(NAME test_sail_fem SOURCES test_sail_fem.cpp DEPS sail::fem LABELS unit)
sail_add_test(NAME test_fem_modal SOURCES test_fem_modal.cpp DEPS sail::fem LABELS unit)
sail_add_test(NAME test_fem_convergence SOURCES test_fem_convergence.cpp DEPS sail::fem LABELS integration)

# Command-line behaviour: help, a successful small export, and failures that leave no file.
set(_cli ${CMAKE_CURRENT_SOURCE_DIR}/run_cli.cmake)
set(_out ${PROJECT_BINARY_DIR}/tests/fem_export_cli.h5)
set(_sails ${PROJECT_SOURCE_DIR}/fem_export/sails)
add_test(NAME fem_export_cli_help COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:fem_export>
         -DARGS=--help -DEXPECT_RC=0 -DEXPECT_TEXT=--static-correction -P ${_cli})
add_test(NAME fem_export_cli_ground_sail COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:fem_export>
         "-DARGS=--sail;${_sails}/ground_20m.yaml;--modes;20;--out;${_out}" -DEXPECT_RC=0
         "-DEXPECT_TEXT=pre-stress: c = " -DOUT=${_out} -DEXPECT_OUT=yes -P ${_cli})
add_test(NAME fem_export_cli_missing_sail COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:fem_export>
         "-DARGS=--sail;${_sails}/no_such.yaml;--out;${_out}" -DEXPECT_RC=nonzero
         -DEXPECT_TEXT=no_such.yaml -DOUT=${_out} -DEXPECT_OUT=no -P ${_cli})
add_test(NAME fem_export_cli_too_many_modes COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:fem_export>
         "-DARGS=--sail;${_sails}/ground_20m.yaml;--modes;100000;--out;${_out}" -DEXPECT_RC=nonzero
         "-DEXPECT_TEXT=out of range" -DOUT=${_out} -DEXPECT_OUT=no -P ${_cli})
add_test(NAME fem_export_cli_bad_option COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:fem_export>
         "-DARGS=--sail;${_sails}/ground_20m.yaml;--select;best" -DEXPECT_RC=nonzero
         "-DEXPECT_TEXT=count, fmax or participation" -P ${_cli})
set_tests_properties(fem_export_cli_help fem_export_cli_ground_sail fem_export_cli_missing_sail
  fem_export_cli_too_many_modes fem_export_cli_bad_option PROPERTIES LABELS unit)
# The paper sail against hand-computed mass properties and an independent CalculiX model.
sail_add_test(NAME test_paper_sail_reference SOURCES test_paper_sail_reference.cpp DEPS sail::fem
  LABELS unit)
