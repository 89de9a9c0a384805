# libFuzzer harnesses of the three parsers (docs/reliability.md "Fuzzing"). Configure a
# separate build with clang, e.g.
#   cmake -S . -B build-fuzz -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
#         -DSAIL_FUZZ=ON -DSAIL_BUILD_TESTS=OFF -DSAIL_BUILD_BENCHMARKS=OFF
#   cmake --build build-fuzz --target sail_fuzzers
# Every target of that build is compiled with -fsanitize=fuzzer-no-link,address,undefined
# (cmake/SailTargets.cmake), so the parsers are instrumented, not only the harnesses; only the
# fuzzers and the few libraries they need are built.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SAIL_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14 "
                      "-DCMAKE_C_COMPILER=clang-14 (Debian packages clang-14 libfuzzer-14-dev)")
endif()

add_custom_target(sail_fuzzers)
function(sail_add_fuzzer name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE ${A_DEPS} sail_warnings)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(sail_fuzzers ${name})
endfunction()

sail_add_fuzzer(fuzz_scenario_config SOURCES fuzz_scenario_config.cpp DEPS sail::scenario_config)
# The sail description parser alone (sail::fem_export would compile Spectra under ASan for nothing).
sail_add_fuzzer(fuzz_sail_description
  SOURCES fuzz_sail_description.cpp ${PROJECT_SOURCE_DIR}/fem_export/src/sail_description.cpp
          ${PROJECT_SOURCE_DIR}/fem_export/src/scallop.cpp
  DEPS sail::common sail::geometry yaml-cpp Eigen3::Eigen)
target_include_directories(fuzz_sail_description PRIVATE ${PROJECT_SOURCE_DIR}/fem_export/include
  ${PROJECT_SOURCE_DIR}/modal_model/include)
sail_add_fuzzer(fuzz_model_reader SOURCES fuzz_model_reader.cpp DEPS sail::modal_model)
# Writes the model-reader seeds (small model files) at run time: no binary files in the repo.
add_executable(fuzz_make_model_seeds make_model_seeds.cpp)
target_link_libraries(fuzz_make_model_seeds PRIVATE sail::modal_model sail_warnings)
target_include_directories(fuzz_make_model_seeds PRIVATE ${PROJECT_SOURCE_DIR}/tests/modal_model)
add_dependencies(sail_fuzzers fuzz_make_model_seeds)
