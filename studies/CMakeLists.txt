# studies: parameter sweeps and Monte Carlo studies over scenarios (library sail::studies and
# the sail_sweep tool, which runs sail_run processes locally or through Slurm).
sail_add_library(NAME studies
  SOURCES src/dispersion.cpp src/study_file.cpp src/study_plan.cpp src/study_exec.cpp
          src/study_collect.cpp
  PUBLIC_DEPS Eigen3::Eigen sail::common sail::scenario_config
  PRIVATE_DEPS sail::fem_export yaml-cpp nlohmann_json::nlohmann_json)
sail_add_executable(NAME sail_sweep SOURCES src/sail_sweep_main.cpp
  DEPS sail::studies sail::scenario_config sail::cli nlohmann_json::nlohmann_json)
sail_add_executable(NAME bench_study_collect SOURCES src/bench_study_collect.cpp
  DEPS sail::studies sail::scenario_config sail::cli nlohmann_json::nlohmann_json)
install(DIRECTORY configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/sailsim/studies)
