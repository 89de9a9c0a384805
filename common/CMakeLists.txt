# common component: library sail::common, the small helpers every loader and tool shares:
# the exception types and number formatting of error messages (sail/common/errors.h) and the YAML
# checks yaml-cpp does not do (sail/common/yaml_checks.h), the enum name tables with "did you
# mean" (sail/common/choices.h), file checksums, folder-name rules
# (sail/common/names.h), folder locks (sail/common/folder_lock.h), child processes without a
# shell (sail/common/child_process.h), the completeness check of PNG files
# (sail/common/png_check.h), gnuplot figures drawn through them (sail/common/gnuplot.h),
# reading and publishing files (sail/common/files.h) and the version of the build
# (sail/common/version.h). Depends on nothing of the project.
sail_add_library(NAME common
  SOURCES src/errors.cpp src/yaml_checks.cpp src/checksum.cpp src/names.cpp src/folder_lock.cpp
          src/child_process.cpp src/png_check.cpp src/files.cpp src/version.cpp
          src/choices.cpp src/gnuplot.cpp
  PRIVATE_DEPS yaml-cpp)

# The version of the build (sail/common/version.h): the project version and the git revision,
# written to sail_version_info.h at configure time and again before each build of sail_common
# (rewritten only when it changes: a new commit or an edited file gives a new revision).
set(_sail_version_dir ${CMAKE_CURRENT_BINARY_DIR}/version)
set(_sail_version_cmd ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR}
    -DOUT=${_sail_version_dir}/sail_version_info.h -DVERSION=${PROJECT_VERSION}
    -P ${PROJECT_SOURCE_DIR}/cmake/SailVersion.cmake)
execute_process(COMMAND ${_sail_version_cmd})
add_custom_target(sail_version_info COMMAND ${_sail_version_cmd}
  BYPRODUCTS ${_sail_version_dir}/sail_version_info.h VERBATIM)
add_dependencies(sail_common sail_version_info)
target_include_directories(sail_common PRIVATE ${_sail_version_dir})

# sail::cli (common/cli/): the command line of every executable on CLI11 (sail/common/cli.h).
add_subdirectory(cli)
