# geometry component: library sail::geometry, the Simbody-free geometry core below the plugin,
# the controllers and the FEM (docs/theory.md sections 3 and 6, docs/frames.md):
#   sail/geometry/constants.h  pi, the paper's P and A_v, vane and lateral-column counts
#   sail/geometry/frames.h     boom directions d_i, the K-frame rotations R_BK_i, the vane normal
#   sail/geometry/optics.h     optical force models, the Sun (SolarPressure), the ideal vane force
#   sail/geometry/lateral.h    the 8 lateral columns and R of Eq. 19 (with its singularity check)
# Depends on Eigen and sail::common (error types) only.
sail_add_library(NAME geometry NO_FORMER_INCLUDE_PATHS
  SOURCES src/frames.cpp src/optics.cpp src/lateral.cpp
  PUBLIC_DEPS Eigen3::Eigen sail::common)

# The installed package keeps the former plugin header sail/srp.h (it held the optical models,
# calcVaneNormal_K and calcR_BK, now here) as a forwarding header, like the other former paths
# (cmake/SailTargets.cmake).
set(_srp ${PROJECT_BINARY_DIR}/former_include_paths/sail/srp.h)
file(WRITE ${_srp} "// Former path of the optical models and frames, kept for downstream projects.\n"
                   "#pragma once\n"
                   "#pragma message(\"sail/srp.h moved to sail/geometry/optics.h and sail/geometry/frames.h\")\n"
                   "#include \"sail/geometry/frames.h\"\n#include \"sail/geometry/optics.h\"\n")
install(FILES ${_srp} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sail)
