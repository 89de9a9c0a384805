# render component: library sail::render (see cmake/SailTargets.cmake) and the sail_render CLI.
# OpenGL comes from libOSMesa alone (PkgConfig::OSMESA): linking libGL as well gives black
# frames (docs/render.md).
# zlib (Debian zlib1g-dev, which libpng-dev and libhdf5-dev bring) compresses the VTK files.
find_package(ZLIB REQUIRED)
sail_add_library(NAME render
  SOURCES
    src/camera.cpp
    src/comparison.cpp
    src/frame_reporter.cpp
    src/gltf.cpp
    src/gl_draw.cpp
    src/image.cpp
    src/osmesa_context.cpp
    src/overlay.cpp
    src/renderer.cpp
    src/sail_view.cpp
    src/scene_builder.cpp
    src/state_history.cpp
    src/vtk_export.cpp
  PUBLIC_DEPS sail::simbody_sail sail::modal_model sail_simbody_deps Eigen3::Eigen
  PRIVATE_DEPS PkgConfig::OSMESA PNG::PNG sail::hdf5_util nlohmann_json::nlohmann_json ZLIB::ZLIB)
# three.js for the HTML viewer (sail_render --html): Debian's libjs-three by default.
set(SAIL_THREE_JS_DIR "/usr/share/javascript/three" CACHE PATH
  "three.js folder (build/three.min.js, examples/js/...) inlined by sail_render --html")
target_compile_definitions(sail_render PRIVATE GL_GLEXT_PROTOTYPES
  SAIL_THREE_JS_DIR="${SAIL_THREE_JS_DIR}")

# The library target is sail_render, so the CLI target has another name and the binary the
# documented one, build/bin/sail_render.
sail_add_executable(NAME sail_render_cli SOURCES src/sail_render_main.cpp DEPS sail::render sail::cli)
set_target_properties(sail_render_cli PROPERTIES OUTPUT_NAME sail_render)
