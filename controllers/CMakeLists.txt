# controllers component (docs/theory.md section 7, docs/controllers.md):
#   sail::controllers_core  sensors, laws, estimator, vane allocation, linear analysis (no Simbody;
#                           frames, vane normal, optics and R from sail::geometry;
#                           former name sail::control, kept as an alias)
#   sail::controllers  the Simbody periodic event handlers (needs sail::simbody_sail)
#   sail_analyze       CLI of the linear closed-loop analysis (needs the model file reader)

# The modal-model reader is only needed by fromModalModel's callers; the header suffices here.
set(_sail_control_modal "")
if(TARGET sail_modal_model)
  set(_sail_control_modal sail::modal_model)
endif()

sail_add_library(NAME controllers_core
  SOURCES src/control.cpp src/vane_allocation.cpp src/closed_loop_analysis.cpp src/faults.cpp
          src/discrete_closed_loop.cpp src/vane_actuation.cpp
  PUBLIC_DEPS sail::geometry Eigen3::Eigen sail::common ${_sail_control_modal}
  PRIVATE_DEPS NLopt::nlopt_cxx nlohmann_json::nlohmann_json)
add_library(sail::control ALIAS sail_controllers_core)  # former name, deprecated (README): removed in the next release
if(NOT TARGET sail_modal_model)
  target_include_directories(sail_controllers_core PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/modal_model/include>)
endif()

if(TARGET sail_modal_model)
  sail_add_executable(NAME sail_analyze SOURCES src/sail_analyze.cpp
    DEPS sail::controllers_core sail::modal_model sail::cli nlohmann_json::nlohmann_json)
endif()

if(TARGET sail_simbody_sail)
  sail_add_library(NAME controllers
    SOURCES src/controller_handler.cpp src/fault_injector.cpp
    PUBLIC_DEPS sail::controllers_core sail::simbody_sail)
endif()
