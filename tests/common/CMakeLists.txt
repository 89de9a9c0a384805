# The platform layer of sail::common (issue 23 items 1-2): reading and publishing files,
# child processes without a shell. Small and quick (a 64 KiB tmpfs for the full disk, skipped
# with the reason when mounting is not possible).
sail_add_test(NAME test_platform SOURCES test_platform.cpp DEPS sail::common GTest::gmock LABELS unit)
# Tests of common/: the check helper and the choice tables every reader and tool uses.
sail_add_test(NAME test_common_checks SOURCES test_common_checks.cpp
  DEPS sail::common LABELS unit)
