# fem_export component: library sail::fem_export (see cmake/SailTargets.cmake).
