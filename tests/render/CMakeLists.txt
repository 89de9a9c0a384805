# Tests of render/: one file per unit (see tests/CMakeLists.txt for sail_add_test).
