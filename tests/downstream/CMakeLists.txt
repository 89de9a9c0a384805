# Installs the project into a scratch prefix and builds a tiny separate project against it with
# find_package(sailsim CONFIG REQUIRED), linking sail::simbody_sail.
if(TARGET sail_simbody_sail)
  add_test(NAME downstream.find_package
    COMMAND ${CMAKE_COMMAND}
      -DSAIL_BINARY_DIR=${PROJECT_BINARY_DIR}
      -DDOWNSTREAM_SOURCE=${CMAKE_CURRENT_SOURCE_DIR}/project
      -DWORK_DIR=${PROJECT_BINARY_DIR}/downstream_test
      -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_downstream.cmake)
  set_tests_properties(downstream.find_package PROPERTIES LABELS integration TIMEOUT 900)
endif()
