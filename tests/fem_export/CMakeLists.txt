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

# CalculiX importer, deck writer and fem_compare; runs the real ccx (calculix-ccx) on small
# decks (a few seconds in total).
sail_add_test(NAME test_fem_calculix SOURCES test_fem_calculix.cpp DEPS sail::fem LABELS unit)
set(_data ${CMAKE_CURRENT_SOURCE_DIR}/data)
set(_ccx_out ${PROJECT_BINARY_DIR}/tests/fem_export_cli_calculix.h5)
add_test(NAME fem_export_cli_calculix_small COMMAND ${CMAKE_COMMAND}
         -DEXE=$<TARGET_FILE:fem_export>
         "-DARGS=--sail;${_data}/small_calculix.yaml;--modes;6;--solver;calculix;--out;${_ccx_out}"
         -DEXPECT_RC=0 "-DEXPECT_TEXT=6 rigid modes" -DOUT=${_ccx_out} -DEXPECT_OUT=yes -P ${_cli})
set(_imp_out ${PROJECT_BINARY_DIR}/tests/fem_import_cli.h5)
add_test(NAME fem_import_cli_help COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:fem_import>
         -DARGS=--help -DEXPECT_RC=0 -DEXPECT_TEXT=--time-unit -P ${_cli})
add_test(NAME fem_import_cli_missing_set COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:fem_import>
         "-DARGS=--calculix;${_data}/no_tip_sets.inp;--out;${_imp_out}" -DEXPECT_RC=nonzero
         "-DEXPECT_TEXT=node set 'TIP1' is missing" -DOUT=${_imp_out} -DEXPECT_OUT=no -P ${_cli})
add_test(NAME fem_compare_cli_missing_file COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:fem_compare>
         "-DARGS=${_data}/none_a.h5;${_data}/none_b.h5" -DEXPECT_RC=nonzero
         -DEXPECT_TEXT=none_a.h5 -P ${_cli})
set_tests_properties(fem_export_cli_calculix_small fem_import_cli_help fem_import_cli_missing_set
  fem_compare_cli_missing_file PROPERTIES LABELS unit)
# The paper sail against hand-computed mass properties and an independent CalculiX model.
sail_add_test(NAME test_paper_sail_reference SOURCES test_paper_sail_reference.cpp DEPS sail::fem
  LABELS unit)
add_test(NAME fem_compare_cli_self COMMAND ${CMAKE_COMMAND} -DEXPORT=$<TARGET_FILE:fem_export>
         -DCOMPARE=$<TARGET_FILE:fem_compare> -DSAIL=${_data}/small_calculix.yaml
         -DDIR=${PROJECT_BINARY_DIR}/tests/scratch/fem_compare_cli_self
         -P ${CMAKE_CURRENT_SOURCE_DIR}/run_compare.cmake)
set_tests_properties(fem_compare_cli_self PROPERTIES LABELS unit)
