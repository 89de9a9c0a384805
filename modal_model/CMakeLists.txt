# modal_model component: library sail::modal_model (see cmake/SailTargets.cmake).
