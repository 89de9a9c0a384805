# scenarios: scenario files, the runner that wires model + plugin + controllers + render, and
# the executables of the shipped studies.
sail_add_library(NAME scenario_config
  SOURCES src/scenario_config.cpp src/run_output.cpp src/run_figures.cpp src/scenario_faults.cpp
  PUBLIC_DEPS Eigen3::Eigen sail::geometry sail::controllers_core sail::common
              nlohmann_json::nlohmann_json
  PRIVATE_DEPS yaml-cpp sail::mission)

sail_add_library(NAME scenarios
  SOURCES src/scenario_runner.cpp src/scenario_cli.cpp src/simulation.cpp src/run_status.cpp src/run_metrics.cpp
          src/parallel_runs.cpp src/run_folder.cpp src/model_cache.cpp src/model_checks.cpp
          src/checkpoint.cpp src/actuation_output.cpp src/heliocentric.cpp
  PUBLIC_DEPS sail::scenario_config sail::controllers sail::simbody_sail sail::mission
  PRIVATE_DEPS sail::render sail::fem_export sail::cli nlohmann_json::nlohmann_json)
target_compile_definitions(sail_scenarios PRIVATE SAIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

foreach(exe sail_run paper_maneuver free_vibration literal_gains)
  sail_add_executable(NAME ${exe} SOURCES src/${exe}_main.cpp DEPS sail::scenarios)
endforeach()
# The scenario programs run sail_render (frames) as a separate program: building one of them
# builds it too (the main job builds only paper_maneuver and what it needs).
foreach(exe sail_run paper_maneuver free_vibration literal_gains)
  add_dependencies(${exe} sail_render_cli)
endforeach()
sail_add_executable(NAME spillover_analysis SOURCES src/spillover_analysis_main.cpp
  src/spillover_discrete.cpp
  DEPS sail::scenarios sail::controllers sail::cli nlohmann_json::nlohmann_json)
install(DIRECTORY configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/sailsim/scenarios)
