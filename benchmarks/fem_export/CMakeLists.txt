# bench_fem_export: cost of the export versus mesh size, and the ratio to SciPy's eigsh and to
# a dense solve (issue 3 item 6). Run by hand: build/benchmarks/fem_export/bench_fem_export.
add_executable(bench_fem_export bench_fem_export.cpp)
target_link_libraries(bench_fem_export PRIVATE sail::fem_export sail::cli sail_warnings)
target_compile_definitions(bench_fem_export PRIVATE SAIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
