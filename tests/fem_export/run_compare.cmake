# fem_compare end to end: exports the small sail (fem_export), compares the file with itself
# (--json, --png) and checks the table (MAC 1 on the diagonal) and that both files exist.
# cmake -DEXPORT=... -DCOMPARE=... -DSAIL=... -DDIR=... -P run_compare.cmake
# Unique per run as well as per test: two suites in one build tree (or ctest --repeat) never
# share it. Removed when the test passes, kept for inspection when it fails.
string(RANDOM LENGTH 12 ALPHABET 0123456789abcdef _run)
set(DIR "${DIR}/run-${_run}")
file(MAKE_DIRECTORY "${DIR}")
execute_process(COMMAND ${EXPORT} --sail ${SAIL} --modes 6 --out ${DIR}/a.h5 --table 0
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "fem_export failed: ${err}")
endif()
execute_process(COMMAND ${COMPARE} ${DIR}/a.h5 ${DIR}/a.h5 --json ${DIR}/c.json --png ${DIR}/mac.png
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "fem_compare failed: ${err}")
endif()
if(NOT out MATCHES "[|] +1 +[0-9.]+ +[+]0[.]000% +1[.]0000")
  message(FATAL_ERROR "mode 1 not paired with itself at MAC 1:\n${out}")
endif()
foreach(f c.json mac.png)
  if(NOT EXISTS "${DIR}/${f}")
    message(FATAL_ERROR "missing ${DIR}/${f}")
  endif()
endforeach()
file(READ "${DIR}/c.json" j)
if(NOT j MATCHES "\"paired_mode_b\": 6")
  message(FATAL_ERROR "JSON lacks the pairing of mode 6:\n${j}")
endif()
file(REMOVE_RECURSE "${DIR}")
