# Benchmarks of scenarios/ (see docs/performance.md).
if(TARGET sail_controllers AND TARGET sail_modal_model)
  sail_add_executable(NAME exp_interval SOURCES exp_interval.cpp DEPS sail::controllers sail::modal_model)
endif()
