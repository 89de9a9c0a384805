# Tests of fem_export/: one file per unit (see tests/CMakeLists.txt for sail_add_test).
sail_add_test(NAME test_sail_description SOURCES test_sail_description.cpp DEPS sail::fem LABELS unit)
sail_add_test(NAME test_fem_elements SOURCES test_fem_elements.cpp DEPS sail::fem LABELS unit)
sail_add_test(NAME test_sail_fem SOURCES test_sail_fem.cpp DEPS sail::fem LABELS unit)
