# Regression test for the Debian Simbody 3.7 / NDEBUG layout mismatch: built with the project's
# Release flags (-DNDEBUG) plus sail_simbody_deps (-UNDEBUG). If the workaround is dropped this
# test segfaults in realizeTopology().
sail_add_test(NAME test_toolchain SOURCES test_simbody_ndebug.cpp DEPS sail_simbody_deps LABELS unit)
