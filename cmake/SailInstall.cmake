# Install the libraries with an exported package: find_package(sailsim CONFIG REQUIRED) then
# link sail::simbody_sail (or any sail:: component).
include(CMakePackageConfigHelpers)
get_property(_sail_targets GLOBAL PROPERTY SAIL_INSTALL_TARGETS)
install(TARGETS ${_sail_targets} sail_hdf5 sail_gmsh sail_simbody_deps sail_warnings
        EXPORT sailsimTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT sailsimTargets NAMESPACE sail::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sailsim)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/sailsimConfig.cmake.in
  ${PROJECT_BINARY_DIR}/sailsimConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sailsim)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/sailsimConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/sailsimConfig.cmake ${PROJECT_BINARY_DIR}/sailsimConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sailsim)
