# Benchmarks of scenarios/ (see docs/performance.md): where the time of a control interval goes.
if(TARGET sail_scenarios)
  sail_add_executable(NAME bench_control_interval SOURCES bench_control_interval.cpp
    DEPS sail::scenarios sail::modal_model sail::cli)
endif()
