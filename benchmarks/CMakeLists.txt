# Benchmarks (Google Benchmark): one executable per component, run by hand (see README).
find_package(benchmark 1.7 REQUIRED CONFIG)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/controllers/CMakeLists.txt)
  add_subdirectory(controllers)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fem_export/CMakeLists.txt)
  add_subdirectory(fem_export)
endif()
