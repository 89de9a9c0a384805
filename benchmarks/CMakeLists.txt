# Benchmarks (Google Benchmark): one executable per component, run by hand (see README).
find_package(benchmark 1.7 REQUIRED CONFIG)
