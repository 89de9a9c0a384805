# controllers component: library sail::controllers (see cmake/SailTargets.cmake).
