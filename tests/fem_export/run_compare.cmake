# fem_compare end to end: exports the small sail (fem_export), compares the file with itself
# (--json, --png) and checks the table (MAC 1 on the diagonal), that both files exist and that
# the PNG is a labelled figure.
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
# The MAC plot is a labelled gnuplot figure (axes, colour bar), not a bare 6 x 6 raster: its
# width (IHDR, bytes 16-19) is at least the 420 px plot area plus the margins.
file(READ "${DIR}/mac.png" ihdr OFFSET 16 LIMIT 4 HEX)
math(EXPR width "0x${ihdr}")
if(width LESS 600)
  message(FATAL_ERROR "mac.png is ${width} px wide, expected a labelled figure (>= 600 px)")
endif()
file(READ "${DIR}/c.json" j)
if(NOT j MATCHES "\"paired_mode_b\": 6")
  message(FATAL_ERROR "JSON lacks the pairing of mode 6:\n${j}")
endif()
file(REMOVE_RECURSE "${DIR}")
