# render component: library sail::render (see cmake/SailTargets.cmake) and the sail_render CLI.
# OpenGL comes from libOSMesa alone (PkgConfig::OSMESA): linking libGL as well gives black
# frames (TOOLCHAIN notes).
sail_add_library(NAME render
  SOURCES
    src/camera.cpp
    src/gl_draw.cpp
    src/image.cpp
    src/osmesa_context.cpp
    src/overlay.cpp
    src/renderer.cpp
    src/scene_builder.cpp
    src/state_history.cpp
  PUBLIC_DEPS sail_simbody_deps Eigen3::Eigen
  PRIVATE_DEPS PkgConfig::OSMESA PNG::PNG sail_hdf5)
target_compile_definitions(sail_render PRIVATE GL_GLEXT_PROTOTYPES)
