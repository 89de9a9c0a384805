# render component: library sail::render (see cmake/SailTargets.cmake).
