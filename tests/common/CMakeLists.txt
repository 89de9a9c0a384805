# Tests of common/: the check helper and the choice tables every reader and tool uses.
sail_add_test(NAME test_common_checks SOURCES test_common_checks.cpp
  DEPS sail::common LABELS unit)
