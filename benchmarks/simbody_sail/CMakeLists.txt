# Benchmarks of simbody_sail/ (run by hand: build/bin/bench_simbody_sail; set SAIL_MODEL_FILE to a
# fem_export model file to add the paper-sail cases).
sail_add_executable(NAME bench_simbody_sail SOURCES bench_flexible_sail.cpp
  DEPS sail::simbody_sail benchmark::benchmark)
