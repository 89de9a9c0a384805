# All third-party packages, found once. The comments at a call say why it looks the way it does.
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED CONFIG)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(Simbody 3.7 REQUIRED CONFIG)
find_package(NLopt 2.7 REQUIRED CONFIG NAMES nlopt_cxx CONFIGS NLoptConfig.cmake)
find_package(Spectra 1.0 REQUIRED CONFIG)
find_package(yaml-cpp 0.7 REQUIRED CONFIG)
find_package(PNG REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED CONFIG)   # target nlohmann_json::nlohmann_json
find_package(CLI11 2.1 REQUIRED CONFIG)            # header-only; the command lines (sail::cli)

# HDF5's C++ API as one imported target (FindHDF5 gives HDF5::HDF5 for C plus a list for C++).
if(NOT TARGET sail_hdf5)
  add_library(sail_hdf5 INTERFACE)
  target_link_libraries(sail_hdf5 INTERFACE HDF5::HDF5 ${HDF5_CXX_LIBRARIES})
  target_include_directories(sail_hdf5 SYSTEM INTERFACE ${HDF5_INCLUDE_DIRS})
  target_compile_definitions(sail_hdf5 INTERFACE ${HDF5_DEFINITIONS})
endif()

# gmsh's C++ API (Debian libgmsh-dev ships no CMake config file): the meshes of the scalloped
# sail family (fem_export/src/scallop.cpp).
find_library(GMSH_LIB gmsh REQUIRED)
find_path(GMSH_INC gmsh.h REQUIRED)
if(NOT TARGET sail_gmsh)
  add_library(sail_gmsh INTERFACE)
  target_link_libraries(sail_gmsh INTERFACE ${GMSH_LIB})
  target_include_directories(sail_gmsh SYSTEM INTERFACE ${GMSH_INC})
endif()

# Debian's libSimTK*.so.3.7 was built without -DNDEBUG, and Simbody's StateImpl.h has data
# members that exist only when NDEBUG is undefined. A translation unit that includes Simbody
# with -DNDEBUG (the Release default) gets a different object layout and crashes in
# realizeTopology(). Upstream fixed this after 3.7 (simbody PR #738). Every target that
# includes a Simbody header links sail_simbody_deps, which appends -UNDEBUG after CMake's
# -DNDEBUG. tests/toolchain/test_simbody_ndebug.cpp crashes if this is lost.
if(NOT TARGET sail_simbody_deps)
  add_library(sail_simbody_deps INTERFACE)
  target_link_libraries(sail_simbody_deps INTERFACE SimTKsimbody SimTKmath SimTKcommon)
  target_compile_options(sail_simbody_deps INTERFACE -UNDEBUG)
  # Asserts stay on in these files; Eigen's internal ones are not wanted there.
  target_compile_definitions(sail_simbody_deps INTERFACE EIGEN_NO_DEBUG)
endif()
