# Tests of modal_model/: one file per unit (see tests/CMakeLists.txt for sail_add_test).
sail_add_test(NAME test_modal_model SOURCES test_modal_model.cpp
  DEPS sail::modal_model GTest::gmock LABELS unit)
sail_add_test(NAME test_modal_model_io SOURCES test_modal_model_io.cpp
  DEPS sail::modal_model sail_hdf5 GTest::gmock LABELS unit)
