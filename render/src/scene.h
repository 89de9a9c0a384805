#pragma once
// Internal: the renderer's intermediate scene (Ground-frame primitives), filled from Simbody
// DecorativeGeometry by SceneBuilder and drawn by drawScene() into whatever GL context is
// current. Nothing here knows how the context was made (OSMesa today, EGL later).

#include <Simbody.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "sail/render/camera.h"
#include "sail/render/overlay.h"
#include "sail/render/renderer.h"

namespace sail::detail {

/// Interleaved vertex as GL reads it.
struct Vertex {
  float p[3];         ///< [m] position in Ground
  float n[3];         ///< normal in Ground (unit; zero for unlit primitives)
  std::uint8_t c[4];  ///< RGBA
};

/// A run of primitives drawn with one GL call.
struct Batch {
  enum class Kind { Triangles, Lines, Points };
  Kind kind = Kind::Triangles;
  bool lit = true;  ///< lighting on (surfaces) or flat colour (lines, points)
  bool transparent = false;
  float size = 1;  ///< [px at output resolution] line width or point size
  std::vector<Vertex> v;
};

/// Text anchored at a Ground point, drawn in screen space over the frame.
struct Label {
  SimTK::Vec3 p_I;
  std::string text;
  Rgb color;
};

struct Scene {
  std::vector<Batch> batches;
  std::vector<Label> labels;
  std::vector<std::string> screenText;  ///< DecorativeText with isScreenText
};

/// Triangle mesh in a geometry's local frame (positions and per-vertex normals).
struct LocalMesh {
  std::vector<SimTK::Vec3> p, n;
  std::vector<std::array<int, 3>> tri;
};

/// Fills a Scene from DecorativeGeometry, placing each item with its body's transform from
/// the State (X_ID = X_IB * X_BD, as Simbody's Visualizer does) and applying scale factors,
/// colour, opacity and representation.
class SceneBuilder : public SimTK::DecorativeGeometryImplementation {
 public:
  SceneBuilder(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& state,
               const RenderOptions& options, Scene& scene)
      : matter_(matter), state_(state), options_(options), scene_(scene) {}

  void implementPointGeometry(const SimTK::DecorativePoint&) override;
  void implementLineGeometry(const SimTK::DecorativeLine&) override;
  void implementBrickGeometry(const SimTK::DecorativeBrick&) override;
  void implementCylinderGeometry(const SimTK::DecorativeCylinder&) override;
  void implementCircleGeometry(const SimTK::DecorativeCircle&) override;
  void implementSphereGeometry(const SimTK::DecorativeSphere&) override;
  void implementEllipsoidGeometry(const SimTK::DecorativeEllipsoid&) override;
  void implementFrameGeometry(const SimTK::DecorativeFrame&) override;
  void implementTextGeometry(const SimTK::DecorativeText&) override;
  void implementMeshGeometry(const SimTK::DecorativeMesh&) override;
  void implementMeshFileGeometry(const SimTK::DecorativeMeshFile&) override;
  void implementTorusGeometry(const SimTK::DecorativeTorus&) override;
  void implementArrowGeometry(const SimTK::DecorativeArrow&) override;
  void implementConeGeometry(const SimTK::DecorativeCone&) override;

  /// Adds per-vertex coloured triangles given in Ground.
  void addColoredMesh(const ColoredMesh& mesh);

 private:
  SimTK::Transform calcX_ID(const SimTK::DecorativeGeometry& g) const;
  static SimTK::Vec3 scaleOf(const SimTK::DecorativeGeometry& g);
  std::array<std::uint8_t, 4> colorOf(const SimTK::DecorativeGeometry& g,
                                      const Rgb& fallback) const;
  void addSurface(const SimTK::DecorativeGeometry& g, const LocalMesh& mesh);
  void addSurface(const SimTK::DecorativeGeometry& g, const LocalMesh& mesh,
                  const SimTK::Transform& X_DL);
  void addPolygonalMesh(const SimTK::DecorativeGeometry& g, const SimTK::PolygonalMesh& mesh);
  void addLines(const SimTK::DecorativeGeometry& g, const std::vector<SimTK::Vec3>& p_D,
                const std::vector<std::array<std::uint8_t, 4>>& colors, float defaultWidth);

  const SimTK::SimbodyMatterSubsystem& matter_;
  const SimTK::State& state_;
  const RenderOptions& options_;
  Scene& scene_;
};

/// Local-frame tessellations (resolution 1 = default density).
LocalMesh makeSphere(double radius, double resolution);
LocalMesh makeCylinderY(double radius, double halfHeight, double resolution);
LocalMesh makeConeZ(double baseRadius, double height, double resolution);  // base at z = 0
LocalMesh makeBrick(const SimTK::Vec3& halfLengths);
LocalMesh makeDisc(double radius, double resolution);
LocalMesh makeTorus(double torusRadius, double tubeRadius, double resolution);

/// Draws \p scene into the current GL context's default framebuffer of size
/// viewportW x viewportH. \p pixelScale multiplies line widths and point sizes (the
/// supersampling factor).
void drawScene(const Scene& scene, const Camera& camera, const CameraPose& pose, int viewportW,
               int viewportH, float pixelScale, const RenderOptions& options);

}  // namespace sail::detail
