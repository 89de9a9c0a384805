# scenarios component: library sail::scenarios (see cmake/SailTargets.cmake).
