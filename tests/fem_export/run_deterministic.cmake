# The same sail file exports to the same bytes (issue 22: deterministic gmsh meshes): fem_export
# runs twice, in two folders, with the same relative arguments and SOURCE_DATE_EPOCH (the time
# stamp written into the file), and the two model files must be identical.
# -DEXE=fem_export -DSAIL=<sail file> -DDIR=<scratch folder>
file(REMOVE_RECURSE ${DIR})
foreach(run a b)
  file(MAKE_DIRECTORY ${DIR}/${run})
  execute_process(COMMAND ${CMAKE_COMMAND} -E env SOURCE_DATE_EPOCH=1766300000
                          ${EXE} --sail ${SAIL} --modes 12 --out model.h5 --table 0
                  WORKING_DIRECTORY ${DIR}/${run} RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "fem_export failed (${rc}): ${err}")
  endif()
endforeach()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${DIR}/a/model.h5 ${DIR}/b/model.h5
                RESULT_VARIABLE same)
if(NOT same EQUAL 0)
  message(FATAL_ERROR "two exports of ${SAIL} differ: ${DIR}/a/model.h5 ${DIR}/b/model.h5")
endif()
message(STATUS "identical model files from two exports of ${SAIL}")
