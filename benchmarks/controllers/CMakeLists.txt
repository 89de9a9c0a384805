# Benchmarks of controllers/ (run by hand: build/bin/bench_controllers).
sail_add_executable(NAME bench_controllers SOURCES bench_controllers.cpp
  DEPS sail::controllers_core benchmark::benchmark)
if(TARGET sail_controllers)
  sail_add_executable(NAME bench_controller_update SOURCES bench_controller_update.cpp
    DEPS sail::controllers benchmark::benchmark_main)
endif()
