# fem_export component: library sail::fem_export (sail description, mesh, elements, pre-stress,
# free-free modes, modal-model export) and the fem_export command-line tool.
# Spectra lives in src/fem_eigen.cpp only (slow to compile). No Simbody here.
sail_add_library(NAME fem_export
  SOURCES
    src/sail_description.cpp
    src/fem_elements.cpp
    src/fem_structure.cpp
    src/sail_fem.cpp
    src/scallop.cpp
    src/scallop_mesh.cpp
    src/fem_eigen.cpp
    src/fem_modal.cpp
    src/fem_calculix_deck.cpp
    src/fem_calculix_deck_scalloped.cpp
    src/fem_calculix_files.cpp
    src/fem_calculix_import.cpp
    src/fem_compare.cpp
    src/fem_convergence.cpp
  PUBLIC_DEPS sail::geometry sail::modal_model sail::common Eigen3::Eigen
  PRIVATE_DEPS yaml-cpp Spectra::Spectra sail_gmsh)
add_library(sail::fem ALIAS sail_fem_export)  # former name, deprecated (README): removed in the next release
target_compile_definitions(sail_fem_export PRIVATE SAIL_VERSION="${PROJECT_VERSION}")

sail_add_executable(NAME fem_export SOURCES src/fem_export_main.cpp DEPS sail::fem_export sail::cli)
sail_add_executable(NAME fem_import SOURCES src/fem_import_main.cpp DEPS sail::fem_export sail::cli)
sail_add_executable(NAME fem_compare SOURCES src/fem_compare_main.cpp
  DEPS sail::fem_export sail::cli nlohmann_json::nlohmann_json)
