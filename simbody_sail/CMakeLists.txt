# simbody_sail component: library sail::simbody_sail (see cmake/SailTargets.cmake).
# The Simbody plugin (FlexibleSail force element), the synthetic test model and the shared
# displacement colour map (docs/simbody_plugin.md); frames, vane normal and the optical models
# come from sail::geometry. sail_simbody_deps is PUBLIC: the public
# header includes Simbody.h, so every user needs its -UNDEBUG (README: Debian's Simbody crashes with NDEBUG).
sail_add_library(NAME simbody_sail
  SOURCES src/colormap.cpp src/flexible_sail.cpp src/synthetic_model.cpp src/sun_gravity.cpp
  PUBLIC_DEPS sail::geometry sail::modal_model sail_simbody_deps Eigen3::Eigen)
