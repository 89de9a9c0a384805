# The command-line conventions of every executable (sail/common/cli.h, docs/command_line.md):
# --help and --version exit 0, an unknown option exits 2 with a message naming it. Label "cli":
# a few milliseconds per program; the release suite runs them (the sanitizer build of the unit
# tests does not build the programs).
set(_tools sail_run paper_maneuver free_vibration literal_gains spillover_analysis sail_sweep
    sail_render_cli fem_export fem_import fem_compare sail_analyze bench_study_collect)
if(SAIL_BUILD_BENCHMARKS)
  list(APPEND _tools bench_fem_export bench_control_interval)
endif()
foreach(_t IN LISTS _tools)
  set(_name ${_t})
  if(_t STREQUAL "sail_render_cli")
    set(_name sail_render)
  endif()
  add_test(NAME cli.${_name}
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:${_t}> -DNAME=${_name} -DVERSION=${PROJECT_VERSION}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/run_common_options.cmake)
  set_tests_properties(cli.${_name} PROPERTIES LABELS cli)
endforeach()

# A deprecated spelling works and says so (fem_import --keep is --ccx-keep; checked with --help,
# which exits before any work).
add_test(NAME cli.deprecated_spelling
  COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:fem_import> "-DARGS=--keep;--help"
          -DDIR=${PROJECT_BINARY_DIR}/tests/scratch/cli.deprecated_spelling -DEXPECT_RC=0
          "-DEXPECT_TEXT=fem_import: note: --keep is deprecated, use --ccx-keep"
          -P ${PROJECT_SOURCE_DIR}/tests/fem_export/run_cli.cmake)
# A value that looks like an option is the option's value: the range check names it (exit 2).
add_test(NAME cli.negative_value
  COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:fem_export> "-DARGS=--modes;-3"
          -DDIR=${PROJECT_BINARY_DIR}/tests/scratch/cli.negative_value -DEXPECT_RC=nonzero
          "-DEXPECT_TEXT=fem_export: error: --modes '-3': expected an integer in \\[1, 1000000\\]"
          -P ${PROJECT_SOURCE_DIR}/tests/fem_export/run_cli.cmake)
# A value option at the end names what it lacks.
add_test(NAME cli.missing_value
  COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:sail_sweep> "-DARGS=study.yaml;--jobs"
          -DDIR=${PROJECT_BINARY_DIR}/tests/scratch/cli.missing_value -DEXPECT_RC=nonzero
          "-DEXPECT_TEXT=sail_sweep: error: --jobs needs a value"
          -P ${PROJECT_SOURCE_DIR}/tests/fem_export/run_cli.cmake)
# spillover_analysis's sampled-loop options: a rate outside its range, an allocation model
# misspelt (a usage error, the message naming the option and the valid values).
add_test(NAME cli.spillover_rate_range
  COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:spillover_analysis> "-DARGS=--discrete;--rate-hz;0"
          -DDIR=${PROJECT_BINARY_DIR}/tests/scratch/cli.spillover_rate_range -DEXPECT_RC=nonzero
          "-DEXPECT_TEXT=spillover_analysis: error: --rate-hz '0': expected a rate in \\(0, 1e6\\] Hz"
          -P ${PROJECT_SOURCE_DIR}/tests/fem_export/run_cli.cmake)
add_test(NAME cli.spillover_allocation_choice
  COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:spillover_analysis>
          "-DARGS=--min-rate;--allocation;exakt"
          -DDIR=${PROJECT_BINARY_DIR}/tests/scratch/cli.spillover_allocation_choice -DEXPECT_RC=nonzero
          "-DEXPECT_TEXT=--allocation 'exakt' is not one of linearised, exact; did you mean 'exact'"
          -P ${PROJECT_SOURCE_DIR}/tests/fem_export/run_cli.cmake)
set_tests_properties(cli.deprecated_spelling cli.negative_value cli.missing_value
                     cli.spillover_rate_range cli.spillover_allocation_choice PROPERTIES LABELS cli)
