#pragma once
/// \file renderer.h
/// Off-screen renderer of Simbody DecorativeGeometry (docs/theory.md section 8): any Simbody
/// system, headless, to an RGBA Image and PNG. OSMesa (software GL, llvmpipe) with a 24-bit
/// depth buffer, two-light shading and supersampling anti-aliasing.
///
/// \par What is drawn
/// Every DecorativeGeometry kind of Simbody 3.7: meshes (PolygonalMesh and mesh files, smooth
/// vertex normals), lines, points, bricks, cylinders, circles, spheres, ellipsoids, tori,
/// cones, arrows (cone head; shaft a line of the line thickness in px, or a cylinder when none is
/// set), frames (red/green/blue axes x/y/z unless a colour is set) and text (scene text as a
/// screen-aligned label at its anchor point; screen text as caption lines). Each item's body
/// (getBodyId() is a MobilizedBodyIndex), transform, scale factors, colour, opacity (translucent
/// items drawn last, far to near, without depth writes), representation (points, wireframe,
/// surface; Hide skips), resolution and line thickness are honoured.

#include <Simbody.h>

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sail/render/camera.h"
#include "sail/render/image.h"
#include "sail/render/overlay.h"

namespace sail {

/// Rendering options that are not part of the camera.
struct RenderOptions {
  int supersample = 2;                     ///< [-] 1..4; render at k x size, box-filter down
  Rgb backgroundTop{0.015, 0.02, 0.05};    ///< background gradient, top row
  Rgb backgroundBottom{0.09, 0.11, 0.19};  ///< background gradient, bottom row
  Rgb defaultColor{0.82, 0.82, 0.85};      ///< for geometry with no colour set
  float defaultLineWidth = 1.5f;           ///< [px] lines without a thickness
  float defaultPointSize = 5.0f;           ///< [px] points
  double ambient = 0.32;                   ///< [-] ambient light level
  bool drawScreenText = true;              ///< screen DecorativeText as caption lines
  /// Decorations for which this returns true are not drawn (empty: draw all); e.g. the
  /// sail's banded membrane meshes when a smooth ColoredMesh replaces them.
  std::function<bool(const SimTK::DecorativeGeometry&)> skipGeometry;
};

/// Triangles with per-vertex colours, in Ground: for content that Simbody decorations cannot
/// express (a PolygonalMesh has one colour), e.g. a membrane coloured by displacement.
struct ColoredMesh {
  std::vector<SimTK::Vec3> p_I;               ///< [m] vertex positions in Ground
  std::vector<Rgb> color;                     ///< per vertex
  std::vector<std::array<int, 3>> triangles;  ///< 0-based vertex indices
  double opacity = 1;                         ///< [-] in [0, 1]
};

/// The renderer. Owns one off-screen GL context (made current for each render call, so
/// several renderers may live in one thread). Not thread-safe.
class Renderer {
 public:
  explicit Renderer(const RenderOptions& options = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Renders what \p system shows for \p state (its decorations of every stage from Topology
  /// to the state's stage, as Simbody's Visualizer collects them) through \p camera, then
  /// \p extra meshes, then the overlay (its caption is followed by screen text). \p state must
  /// be realized to Stage::Position at least. Image size is the camera's.
  Image render(const SimTK::MultibodySystem& system, const SimTK::State& state,
               const Camera& camera, const Overlay& overlay = {},
               const std::vector<ColoredMesh>& extra = {});

  /// Same for a given list of decorations (body ids refer to \p matter's bodies).
  Image renderGeometry(const SimTK::Array_<SimTK::DecorativeGeometry>& geometry,
                       const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& state,
                       const Camera& camera, const Overlay& overlay = {},
                       const std::vector<ColoredMesh>& extra = {});

  const RenderOptions& getOptions() const { return options_; }

  class Context;  ///< the GL context interface (OSMesa implementation in osmesa_context.cpp)
 private:
  RenderOptions options_;
  std::unique_ptr<Context> context_;
};

}  // namespace sail
