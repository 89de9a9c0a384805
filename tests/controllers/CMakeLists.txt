# Tests of controllers/: one file per unit (see tests/CMakeLists.txt for sail_add_test).
sail_add_test(NAME test_vane_allocation SOURCES test_vane_allocation.cpp
  DEPS sail::controllers_core NLopt::nlopt_cxx LABELS unit)
sail_add_test(NAME test_control SOURCES test_control.cpp DEPS sail::controllers_core LABELS unit)
sail_add_test(NAME test_closed_loop_analysis SOURCES test_closed_loop_analysis.cpp
  DEPS sail::controllers_core LABELS unit)
sail_add_test(NAME test_discrete_closed_loop SOURCES test_discrete_closed_loop.cpp
  DEPS sail::controllers_core LABELS unit)
if(TARGET sail_analyze)
  sail_add_test(NAME test_sail_analyze SOURCES test_sail_analyze.cpp
    DEPS sail::controllers_core sail::modal_model nlohmann_json::nlohmann_json LABELS unit)
  add_dependencies(test_sail_analyze sail_analyze)
endif()
if(TARGET sail_controllers)
  sail_add_test(NAME test_controller_handler SOURCES test_controller_handler.cpp
    DEPS sail::controllers LABELS unit)
  # Replaces malloc in its own executable to count the update's heap allocations.
  sail_add_test(NAME test_controller_allocations SOURCES test_controller_allocations.cpp
    DEPS sail::controllers LABELS unit)
endif()
sail_add_test(NAME test_controllers_real_model SOURCES test_controllers_real_model.cpp
  DEPS sail::controllers_core sail::modal_model LABELS integration)
add_dependencies(test_controllers_real_model fem_export)  # its export must succeed (no skip)
sail_add_test(NAME test_vane_actuation SOURCES test_vane_actuation.cpp
  DEPS sail::controllers_core LABELS unit)
