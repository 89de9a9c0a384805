# cmake -P script: install, configure + build the downstream project, run it.
# Unique per run as well as per test: two suites in one build tree (or ctest --repeat) never
# share it. Removed when the test passes, kept for inspection when it fails.
string(RANDOM LENGTH 12 ALPHABET 0123456789abcdef _run)
set(WORK_DIR "${WORK_DIR}/run-${_run}")
file(MAKE_DIRECTORY "${WORK_DIR}")
set(prefix ${WORK_DIR}/prefix)
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "downstream test: command failed (${rc}): ${ARGN}")
  endif()
endfunction()
run(${CMAKE_COMMAND} --install ${SAIL_BINARY_DIR} --prefix ${prefix})
run(${CMAKE_COMMAND} -S ${DOWNSTREAM_SOURCE} -B ${WORK_DIR}/build
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=${BUILD_TYPE})
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run(${WORK_DIR}/build/downstream_sail)
run(${WORK_DIR}/build/downstream_former_names)
file(REMOVE_RECURSE "${WORK_DIR}")
