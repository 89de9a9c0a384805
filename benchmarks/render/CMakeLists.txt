# Frames per second of the off-screen renderer on the paper's sail mesh (run by hand:
# build/bin/bench_render).
add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE sail::render benchmark::benchmark_main sail_warnings)
