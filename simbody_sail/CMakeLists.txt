# simbody_sail component: library sail::simbody_sail (see cmake/SailTargets.cmake).
