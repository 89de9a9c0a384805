# mission component: library sail::mission, heliocentric motion of a point-mass sail and the
# minimum-time transfer between circular orbits (docs/mission.md):
#   sail/mission/orbit.h              constants, canonical units, orbit elements, ideal-sail
#                                     thrust, cone/clock angles, a point-mass propagator
#   sail/mission/min_time_transfer.h  Kelley's minimum-time transfer by indirect shooting
# Depends on Eigen and sail::common only. Executable sail_transfer.
sail_add_library(NAME mission NO_FORMER_INCLUDE_PATHS
  SOURCES src/orbit.cpp src/min_time_transfer.cpp
  PUBLIC_DEPS Eigen3::Eigen sail::common)

sail_add_executable(NAME sail_transfer SOURCES src/sail_transfer_main.cpp
  DEPS sail::mission sail::cli sail::scenarios nlohmann_json::nlohmann_json)
