# Tests of fem_export/: one file per unit (see tests/CMakeLists.txt for sail_add_test).
sail_add_test(NAME test_sail_description SOURCES test_sail_description.cpp DEPS sail::fem_export LABELS unit)
sail_add_test(NAME test_fem_elements SOURCES test_fem_elements.cpp DEPS sail::fem_export LABELS unit)
sail_add_test(NAME test_sail_fem SOURCES test_sail_fem.cpp DEPS sail::fem_export LABELS unit)
sail_add_test(NAME test_edge_cord SOURCES test_edge_cord.cpp DEPS sail::fem_export LABELS unit)
sail_add_test(NAME test_scallop SOURCES test_scallop.cpp DEPS sail::fem_export LABELS unit)
sail_add_test(NAME test_fem_modal SOURCES test_fem_modal.cpp DEPS sail::fem_export LABELS unit)
sail_add_test(NAME test_fem_compare SOURCES test_fem_compare.cpp DEPS sail::fem_export LABELS unit)
sail_add_test(NAME test_fem_convergence_verdict SOURCES test_fem_convergence_verdict.cpp
  DEPS sail::fem_export LABELS unit)
sail_add_test(NAME test_fem_convergence SOURCES test_fem_convergence.cpp DEPS sail::fem_export LABELS integration)

# Command-line behaviour: help, a successful small export, and failures that leave no file.
# Every test has its own scratch folder (tests/scratch/<test name>, "%DIR%" in ARGS/OUT).
set(_cli ${CMAKE_CURRENT_SOURCE_DIR}/run_cli.cmake)
set(_sails ${PROJECT_SOURCE_DIR}/fem_export/sails)
set(_data ${CMAKE_CURRENT_SOURCE_DIR}/data)
function(sail_fem_cli_test name)
  cmake_parse_arguments(A "" "EXE" "ARGS;OPTIONS" ${ARGN})
  if(NOT A_EXE)
    set(A_EXE fem_export)
  endif()
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:${A_EXE}>
           "-DARGS=${A_ARGS}" -DDIR=${PROJECT_BINARY_DIR}/tests/scratch/${name} ${A_OPTIONS}
           -P ${_cli})
  set_tests_properties(${name} PROPERTIES LABELS unit)
endfunction()
sail_fem_cli_test(fem_export_cli_help ARGS --help
  OPTIONS -DEXPECT_RC=0 -DEXPECT_TEXT=--static-correction)
sail_fem_cli_test(fem_export_cli_ground_sail
  ARGS --sail ${_sails}/ground_20m.yaml --modes 20 --out %DIR%/m.h5
  OPTIONS -DEXPECT_RC=0 "-DEXPECT_TEXT=pre-stress: c = " -DOUT=%DIR%/m.h5 -DEXPECT_OUT=yes)
sail_fem_cli_test(fem_export_cli_missing_sail ARGS --sail ${_sails}/no_such.yaml --out %DIR%/m.h5
  OPTIONS -DEXPECT_RC=nonzero -DEXPECT_TEXT=no_such.yaml -DOUT=%DIR%/m.h5 -DEXPECT_OUT=no)
sail_fem_cli_test(fem_export_cli_too_many_modes
  ARGS --sail ${_sails}/ground_20m.yaml --modes 100000 --out %DIR%/m.h5
  OPTIONS -DEXPECT_RC=nonzero "-DEXPECT_TEXT=out of range" -DOUT=%DIR%/m.h5 -DEXPECT_OUT=no)
sail_fem_cli_test(fem_export_cli_bad_option ARGS --sail ${_sails}/ground_20m.yaml --select best
  OPTIONS -DEXPECT_RC=nonzero "-DEXPECT_TEXT=is not one of count, fmax, participation")
# Issue 10 item 5: the output may not be the input, --sail may not be a directory, --out
# may not be a directory.
sail_fem_cli_test(fem_export_cli_out_is_input ARGS --sail %DIR%/input.yaml --out %DIR%/input.yaml
  OPTIONS -DCOPY=${_data}/tiny_sail.yaml -DEXPECT_RC=nonzero
          "-DEXPECT_TEXT=is the sail description given as --sail")
sail_fem_cli_test(fem_export_cli_out_is_input_other_spelling
  ARGS --sail %DIR%/input.yaml --out %DIR%/./input.yaml
  OPTIONS -DCOPY=${_data}/tiny_sail.yaml -DEXPECT_RC=nonzero "-DEXPECT_TEXT=refusing to overwrite")
sail_fem_cli_test(fem_export_cli_sail_is_directory ARGS --sail %DIR% --out %DIR%/m.h5
  OPTIONS -DEXPECT_RC=nonzero "-DEXPECT_TEXT=is a directory" -DOUT=%DIR%/m.h5 -DEXPECT_OUT=no)
sail_fem_cli_test(fem_export_cli_out_is_directory ARGS --sail ${_data}/tiny_sail.yaml --out %DIR%
  OPTIONS -DEXPECT_RC=nonzero "-DEXPECT_TEXT=--out .* is a directory")
# Item 10: a sail file that leaves sections out says which defaults it used; an empty one fails.
sail_fem_cli_test(fem_export_cli_lists_defaults
  ARGS --sail ${_data}/tiny_sail.yaml --modes 10 --out %DIR%/m.h5 --table 0
  OPTIONS -DEXPECT_RC=0 "-DEXPECT_TEXT=defaults used .*hub.mass = 291.05 kg" -DOUT=%DIR%/m.h5
          -DEXPECT_OUT=yes)
sail_fem_cli_test(fem_export_cli_empty_sail ARGS --sail ${_data}/comments_only.yaml --out %DIR%/m.h5
  OPTIONS -DEXPECT_RC=nonzero "-DEXPECT_TEXT=comments_only.yaml: the sail description is empty"
          -DOUT=%DIR%/m.h5 -DEXPECT_OUT=no)
# Item 11: duplicate keys name both lines.
sail_fem_cli_test(fem_export_cli_duplicate_key
  ARGS --sail ${_data}/duplicate_key.yaml --out %DIR%/m.h5
  OPTIONS -DEXPECT_RC=nonzero
          "-DEXPECT_TEXT=duplicate key 'membrane.divisions' at line 6 \\(first given at line 4\\)"
          -DOUT=%DIR%/m.h5 -DEXPECT_OUT=no)
# Item 8: far more divisions than memory: refused up front, naming the key and the memory.
sail_fem_cli_test(fem_export_cli_divisions_beyond_memory
  ARGS --sail ${_data}/huge_mesh.yaml --out %DIR%/m.h5
  OPTIONS -DEXPECT_RC=nonzero "-DEXPECT_TEXT=key 'membrane.divisions' = 100000: .* GB of memory"
          -DOUT=%DIR%/m.h5 -DEXPECT_OUT=no)
# Edge cords (docs/fem_validation.md): an export with cords, a bad value named with its key and
# range (no file written), and the CalculiX deck writer refusing them (no file written).
sail_fem_cli_test(fem_export_cli_edge_cord
  ARGS --sail ${_data}/edge_cord_small.yaml --modes 8 --out %DIR%/m.h5 --table 0
  OPTIONS -DEXPECT_RC=0 "-DEXPECT_TEXT=edge cords \\(outer edges, bonded, 12 elements\\), tension 0.5 N"
          -DOUT=%DIR%/m.h5 -DEXPECT_OUT=yes)
sail_fem_cli_test(fem_export_cli_edge_cord_bad
  ARGS --sail ${_data}/edge_cord_bad.yaml --out %DIR%/m.h5
  OPTIONS -DEXPECT_RC=nonzero
          "-DEXPECT_TEXT=edge_cord_bad.yaml: key 'edge_cord.tension' = -2 \\[N\\]: out of the valid range \\(0, 1000000"
          -DOUT=%DIR%/m.h5 -DEXPECT_OUT=no)
sail_fem_cli_test(fem_export_cli_edge_cord_calculix
  ARGS --sail ${_data}/edge_cord_small.yaml --modes 6 --solver calculix --out %DIR%/m.h5
  OPTIONS -DEXPECT_RC=nonzero "-DEXPECT_TEXT=does not write edge cords" -DOUT=%DIR%/m.h5
          -DEXPECT_OUT=no)
# Convergence study (docs/fem_validation.md): the verdict written with the base model; both
# families; --levels out of range is a usage error.
sail_fem_cli_test(fem_export_cli_convergence_out
  ARGS --sail ${_data}/tiny_sail.yaml --modes 6 --convergence --out %DIR%/m.h5
  OPTIONS -DEXPECT_RC=0 "-DEXPECT_TEXT=converged modes:.*with the convergence verdict"
          -DOUT=%DIR%/m.h5 -DEXPECT_OUT=yes)
sail_fem_cli_test(fem_export_cli_convergence_scalloped
  ARGS --sail ${_data}/scalloped_coarse.yaml --modes 6 --convergence --levels 3
  OPTIONS -DEXPECT_RC=0
          "-DEXPECT_TEXT=scalloped edges .*element size 16 m, element size 8 m, element size 4 m.*< 1e-3: ok.*\\(ok\\)"
          "-DREJECT_TEXT=NOT below")
sail_fem_cli_test(fem_export_cli_convergence_levels
  ARGS --sail ${_data}/tiny_sail.yaml --convergence --levels 4
  OPTIONS -DEXPECT_RC=nonzero "-DEXPECT_TEXT=--levels 4: expected 2 or 3")
# The exporter under faults (full disk on a small tmpfs; skipped when mounting is impossible).
sail_add_test(NAME test_fem_export_faults SOURCES test_fem_export_faults.cpp
  DEPS sail::modal_model LABELS unit)
add_dependencies(test_fem_export_faults fem_export)

# CalculiX importer, deck writer and fem_compare; runs the real ccx (calculix-ccx) on small
# decks (a few seconds in total; test_fem_calculix_prestress: the scalloped family's imposed
# pre-stress, ~30 s).
sail_add_test(NAME test_fem_calculix SOURCES test_fem_calculix.cpp DEPS sail::fem_export LABELS unit)
# Decks written by hand in users' styles (issue 24): output requests, *EQUATION, pre-tension
# sections, solids (mass from ccx's EMAS), --ccx-keep, errors naming file, line and card.
sail_add_test(NAME test_fem_calculix_decks SOURCES test_fem_calculix_decks.cpp DEPS sail::fem_export LABELS unit)
sail_add_test(NAME test_fem_calculix_prestress SOURCES test_fem_calculix_prestress.cpp DEPS sail::fem_export LABELS unit)
sail_fem_cli_test(fem_export_cli_calculix_small
  ARGS --sail ${_data}/small_calculix.yaml --modes 6 --solver calculix --out %DIR%/m.h5
  OPTIONS -DEXPECT_RC=0 "-DEXPECT_TEXT=6 rigid modes" -DOUT=%DIR%/m.h5 -DEXPECT_OUT=yes)
sail_fem_cli_test(fem_export_cli_calculix_scalloped
  ARGS --sail ${_data}/scalloped_small.yaml --modes 6 --solver calculix --out %DIR%/m.h5
  OPTIONS -DEXPECT_RC=0 "-DEXPECT_TEXT=calculix pre-stress step: 928 initial-stress points"
          -DOUT=%DIR%/m.h5 -DEXPECT_OUT=yes)
sail_fem_cli_test(fem_import_cli_help EXE fem_import ARGS --help
  OPTIONS -DEXPECT_RC=0 -DEXPECT_TEXT=--time-unit)
sail_fem_cli_test(fem_import_cli_missing_set EXE fem_import
  ARGS --calculix ${_data}/no_tip_sets.inp --out %DIR%/m.h5
  OPTIONS -DEXPECT_RC=nonzero "-DEXPECT_TEXT=node set 'TIP1' is missing" -DOUT=%DIR%/m.h5
          -DEXPECT_OUT=no)
# Issue 24: the example deck of docs/calculix.md as documented (no output requests of its
# own; a kept run folder under --scratch), and a --scratch that cannot be a folder (exit 2).
sail_fem_cli_test(fem_import_cli_example_deck EXE fem_import
  ARGS --calculix ${PROJECT_SOURCE_DIR}/fem_export/examples/ground_20m_coarse.inp --time-unit 100
       --thickness-scale 40000 --modes 10 --out %DIR%/m.h5 --ccx-keep --scratch %DIR%/runs
  OPTIONS -DEXPECT_RC=0 "-DEXPECT_TEXT=run folder kept: .*/runs/sail_ccx_.*6 rigid"
          -DOUT=%DIR%/m.h5 -DEXPECT_OUT=yes)
sail_fem_cli_test(fem_import_cli_scratch_not_a_folder EXE fem_import
  ARGS --calculix ${PROJECT_SOURCE_DIR}/fem_export/examples/ground_20m_coarse.inp
       --out %DIR%/m.h5 --scratch %DIR%/input.yaml/sub
  OPTIONS -DCOPY=${_data}/tiny_sail.yaml -DEXPECT_RC=2
          "-DEXPECT_TEXT=--scratch: scratch folder .*input.yaml/sub' cannot be created"
          -DOUT=%DIR%/m.h5 -DEXPECT_OUT=no)
sail_fem_cli_test(fem_compare_cli_missing_file EXE fem_compare
  ARGS ${_data}/none_a.h5 ${_data}/none_b.h5
  OPTIONS -DEXPECT_RC=nonzero -DEXPECT_TEXT=none_a.h5)
# The paper sail against hand-computed mass properties and an independent CalculiX model.
sail_add_test(NAME test_paper_sail_reference SOURCES test_paper_sail_reference.cpp DEPS sail::fem_export
  LABELS unit)
add_test(NAME fem_compare_cli_self COMMAND ${CMAKE_COMMAND} -DEXPORT=$<TARGET_FILE:fem_export>
         -DCOMPARE=$<TARGET_FILE:fem_compare> -DSAIL=${_data}/small_calculix.yaml
         -DDIR=${PROJECT_BINARY_DIR}/tests/scratch/fem_compare_cli_self
         -P ${CMAKE_CURRENT_SOURCE_DIR}/run_compare.cmake)
set_tests_properties(fem_compare_cli_self PROPERTIES LABELS unit)
# Issue 22: the scalloped family's gmsh mesh is deterministic: the same file, the same bytes.
add_test(NAME fem_export_cli_scalloped_deterministic
  COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:fem_export>
          -DSAIL=${_sails}/scalloped_150m.yaml
          -DDIR=${PROJECT_BINARY_DIR}/tests/scratch/fem_export_cli_scalloped_deterministic
          -P ${CMAKE_CURRENT_SOURCE_DIR}/run_deterministic.cmake)
set_tests_properties(fem_export_cli_scalloped_deterministic PROPERTIES LABELS unit)
