# geometry component: library sail::geometry, the Simbody-free geometry core below the plugin,
# the controllers and the FEM (docs/theory.md sections 3 and 6, docs/frames.md):
#   sail/geometry/constants.h  pi, the paper's P and A_v, vane and lateral-column counts
#   sail/geometry/frames.h     boom directions d_i, the K-frame rotations R_BK_i, the vane normal
#   sail/geometry/optics.h     optical force models, the Sun (SolarPressure), the ideal vane force
#   sail/geometry/lateral.h    the 8 lateral columns and R of Eq. 19 (with its singularity check)
# Depends on Eigen and sail::common (error types) only.
sail_add_library(NAME geometry
  SOURCES src/frames.cpp src/optics.cpp src/lateral.cpp
  PUBLIC_DEPS Eigen3::Eigen sail::common)
