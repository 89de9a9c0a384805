# common component: library sail::common, the small helpers every loader and tool shares:
# the exception types and number formatting of error messages (sail/common/errors.h) and the YAML
# checks yaml-cpp does not do (sail/common/yaml_checks.h), the enum name tables with "did you
# mean" (sail/common/choices.h), file checksums, folder-name rules
# (sail/common/names.h), folder locks (sail/common/folder_lock.h), child processes without a
# shell (sail/common/child_process.h) and the completeness check of PNG files
# (sail/common/png_check.h). Depends on nothing of the project.
sail_add_library(NAME common
  SOURCES src/errors.cpp src/yaml_checks.cpp src/checksum.cpp src/names.cpp src/folder_lock.cpp
          src/child_process.cpp src/png_check.cpp src/choices.cpp
  PRIVATE_DEPS yaml-cpp)
