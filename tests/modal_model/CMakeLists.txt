# Tests of modal_model/: one file per unit (see tests/CMakeLists.txt for sail_add_test).
