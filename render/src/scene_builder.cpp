// SceneBuilder: Simbody DecorativeGeometry -> Ground-frame primitives (see scene.h).
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sail/common/errors.h"
#include "sail/geometry/constants.h"
#include "scene.h"

namespace sail::detail {
namespace {

using SimTK::Transform;
using SimTK::Vec3;

int segments(double base, double resolution) {
  const double r = resolution > 0 ? resolution : 1.0;
  return std::clamp(static_cast<int>(std::lround(base * r)), 3, 512);
}

Vertex makeVertex(const Vec3& p, const Vec3& n, const std::array<std::uint8_t, 4>& c) {
  Vertex v{};
  for (int k = 0; k < 3; ++k) {
    v.p[k] = static_cast<float>(p[k]);
    v.n[k] = static_cast<float>(n[k]);
  }
  for (int k = 0; k < 4; ++k) v.c[k] = c[k];
  return v;
}

std::uint8_t toByte(double c) {
  return static_cast<std::uint8_t>(std::lround(255.0 * std::clamp(c, 0.0, 1.0)));
}

/// Surface of revolution around z through the profile (r_k, z_k, normal (nr_k, nz_k)).
void revolve(LocalMesh& m, const std::vector<std::array<double, 4>>& profile, int slices) {
  const int base = static_cast<int>(m.p.size());
  const int rings = static_cast<int>(profile.size());
  for (int i = 0; i <= slices; ++i) {
    const double a = 2 * sail::kPi * i / slices, c = std::cos(a), s = std::sin(a);
    for (const auto& q : profile) {
      m.p.emplace_back(q[0] * c, q[0] * s, q[1]);
      m.n.emplace_back(q[2] * c, q[2] * s, q[3]);
    }
  }
  for (int i = 0; i < slices; ++i)
    for (int j = 0; j + 1 < rings; ++j) {
      const int a = base + i * rings + j, b = a + rings;
      m.tri.push_back({a, b, a + 1});
      m.tri.push_back({a + 1, b, b + 1});
    }
}

/// Rotation taking local z to \p dir_D.
SimTK::Rotation zTo(const SimTK::UnitVec3& dir) {
  const Vec3 z = dir.asVec3();
  const Vec3 x = dir.perp().asVec3();
  SimTK::Mat33 m;
  m.col(0) = x;
  m.col(1) = z % x;
  m.col(2) = z;
  return SimTK::Rotation(m, true);
}

}  // namespace

// ---- tessellations -----------------------------------------------------------------------

LocalMesh makeSphere(double radius, double resolution) {
  LocalMesh m;
  const int stacks = segments(12, resolution), slices = 2 * stacks;
  std::vector<std::array<double, 4>> profile;
  for (int j = 0; j <= stacks; ++j) {
    const double t = sail::kPi * j / stacks;  // from the south pole up
    profile.push_back({radius * std::sin(t), -radius * std::cos(t), std::sin(t), -std::cos(t)});
  }
  revolve(m, profile, slices);
  return m;
}

LocalMesh makeConeZ(double baseRadius, double height, double resolution) {
  LocalMesh m;
  const int slices = segments(24, resolution);
  const double len = std::hypot(baseRadius, height);
  const double nr = height / len, nz = baseRadius / len;
  revolve(m, {{baseRadius, 0, nr, nz}, {0, height, nr, nz}}, slices);
  revolve(m, {{0, 0, 0, -1}, {baseRadius, 0, 0, -1}}, slices);  // base cap
  return m;
}

LocalMesh makeCylinderY(double radius, double halfHeight, double resolution) {
  LocalMesh z;
  const int slices = segments(24, resolution);
  revolve(z, {{radius, -halfHeight, 1, 0}, {radius, halfHeight, 1, 0}}, slices);
  revolve(z, {{0, -halfHeight, 0, -1}, {radius, -halfHeight, 0, -1}}, slices);
  revolve(z, {{radius, halfHeight, 0, 1}, {0, halfHeight, 0, 1}}, slices);
  // Built around z; Simbody's cylinder axis is y: (x, y, z) -> (x, z, -y) keeps handedness.
  for (Vec3& p : z.p) p = Vec3(p[0], p[2], -p[1]);
  for (Vec3& n : z.n) n = Vec3(n[0], n[2], -n[1]);
  return z;
}

LocalMesh makeDisc(double radius, double resolution) {
  LocalMesh m;
  revolve(m, {{0, 0, 0, 1}, {radius, 0, 0, 1}}, segments(32, resolution));
  return m;
}

LocalMesh makeTorus(double torusRadius, double tubeRadius, double resolution) {
  LocalMesh m;
  const int tube = segments(12, resolution), around = segments(32, resolution);
  std::vector<std::array<double, 4>> profile;
  for (int j = 0; j <= tube; ++j) {
    const double t = 2 * sail::kPi * j / tube;
    profile.push_back({torusRadius + tubeRadius * std::cos(t), tubeRadius * std::sin(t),
                       std::cos(t), std::sin(t)});
  }
  revolve(m, profile, around);
  return m;
}

LocalMesh makeBrick(const Vec3& h) {
  LocalMesh m;
  for (int axis = 0; axis < 3; ++axis)
    for (int sign = -1; sign <= 1; sign += 2) {
      const int u = (axis + 1) % 3, w = (axis + 2) % 3;
      Vec3 n(0);
      n[axis] = sign;
      const int base = static_cast<int>(m.p.size());
      const double cu[4] = {-1, 1, 1, -1}, cw[4] = {-1, -1, 1, 1};
      for (int k = 0; k < 4; ++k) {
        Vec3 p(0);
        p[axis] = sign * h[axis];
        p[u] = cu[k] * h[u];
        p[w] = cw[k] * h[w];
        m.p.push_back(p);
        m.n.push_back(n);
      }
      if (sign > 0) {
        m.tri.push_back({base, base + 1, base + 2});
        m.tri.push_back({base, base + 2, base + 3});
      } else {
        m.tri.push_back({base, base + 2, base + 1});
        m.tri.push_back({base, base + 3, base + 2});
      }
    }
  return m;
}

// ---- common placement --------------------------------------------------------------------

Transform SceneBuilder::calcX_ID(const SimTK::DecorativeGeometry& g) const {
  const int id = g.getBodyId();
  if (id < 0 || id >= matter_.getNumBodies())
    throw sail::InputError("Renderer: decoration body id " + std::to_string(id) + " outside [0, " +
                           std::to_string(matter_.getNumBodies()) + ")");
  if (id == 0) return g.getTransform();
  const Transform& X_IB =
      matter_.getMobilizedBody(SimTK::MobilizedBodyIndex(id)).getBodyTransform(state_);
  return X_IB * g.getTransform();
}

Vec3 SceneBuilder::scaleOf(const SimTK::DecorativeGeometry& g) {
  Vec3 s = g.getScaleFactors();
  for (int k = 0; k < 3; ++k)
    if (!(s[k] > 0)) s[k] = 1;
  return s;
}

std::array<std::uint8_t, 4> SceneBuilder::colorOf(const SimTK::DecorativeGeometry& g,
                                                  const Rgb& fallback) const {
  const Vec3& c = g.getColor();
  const double o = g.getOpacity();
  const double a = (o >= 0 && o <= 1) ? o : 1.0;
  if (c[0] < 0) return {toByte(fallback[0]), toByte(fallback[1]), toByte(fallback[2]), toByte(a)};
  return {toByte(c[0]), toByte(c[1]), toByte(c[2]), toByte(a)};
}

void SceneBuilder::addSurface(const SimTK::DecorativeGeometry& g, const LocalMesh& m) {
  addSurface(g, m, Transform());
}

void SceneBuilder::addSurface(const SimTK::DecorativeGeometry& g, const LocalMesh& m,
                              const Transform& X_DL) {
  const auto rep = g.getRepresentation();
  if (rep == SimTK::DecorativeGeometry::Hide) return;
  const Transform X_ID = calcX_ID(g);
  const Vec3 s = scaleOf(g);
  const auto color = colorOf(g, options_.defaultColor);
  // Positions: p_I = X_ID (s .* (X_DL p_L)); normals with the inverse-transpose of the scale.
  std::vector<Vertex> v(m.p.size());
  for (std::size_t i = 0; i < m.p.size(); ++i) {
    const Vec3 p_D = X_DL * m.p[i];
    const Vec3 n_D = X_DL.R() * m.n[i];
    const Vec3 ps(p_D[0] * s[0], p_D[1] * s[1], p_D[2] * s[2]);
    Vec3 ns(n_D[0] / s[0], n_D[1] / s[1], n_D[2] / s[2]);
    const double len = ns.norm();
    if (len > 0) ns /= len;
    v[i] = makeVertex(X_ID * ps, X_ID.R() * ns, color);
  }
  Batch b;
  b.transparent = color[3] < 255;
  if (rep == SimTK::DecorativeGeometry::DrawPoints) {
    b.kind = Batch::Kind::Points;
    b.lit = false;
    b.size = g.getLineThickness() > 0 ? 3.0f * static_cast<float>(g.getLineThickness())
                                      : options_.defaultPointSize * 0.6f;
    b.v = std::move(v);
  } else if (rep == SimTK::DecorativeGeometry::DrawWireframe) {
    b.kind = Batch::Kind::Lines;
    b.lit = false;
    b.size = g.getLineThickness() > 0 ? static_cast<float>(g.getLineThickness())
                                      : options_.defaultLineWidth * 0.67f;
    for (const auto& t : m.tri)
      for (int e = 0; e < 3; ++e) {
        b.v.push_back(v[static_cast<std::size_t>(t[e])]);
        b.v.push_back(v[static_cast<std::size_t>(t[(e + 1) % 3])]);
      }
  } else {
    b.kind = Batch::Kind::Triangles;
    b.v.reserve(3 * m.tri.size());
    for (const auto& t : m.tri) {
      // Two-sided lighting decides front and back by winding: make every triangle wind
      // counter-clockwise about its vertex normals.
      const Vertex& a = v[static_cast<std::size_t>(t[0])];
      const Vertex& b1 = v[static_cast<std::size_t>(t[1])];
      const Vertex& c = v[static_cast<std::size_t>(t[2])];
      const Vec3 pa(a.p[0], a.p[1], a.p[2]);
      const Vec3 face =
          (Vec3(b1.p[0], b1.p[1], b1.p[2]) - pa) % (Vec3(c.p[0], c.p[1], c.p[2]) - pa);
      const Vec3 nsum(a.n[0] + b1.n[0] + c.n[0], a.n[1] + b1.n[1] + c.n[1],
                      a.n[2] + b1.n[2] + c.n[2]);
      const bool flip = ~face * nsum < 0;
      b.v.push_back(a);
      b.v.push_back(flip ? c : b1);
      b.v.push_back(flip ? b1 : c);
    }
  }
  if (!b.v.empty()) scene_.batches.push_back(std::move(b));
}

void SceneBuilder::addLines(const SimTK::DecorativeGeometry& g, const std::vector<Vec3>& p_D,
                            const std::vector<std::array<std::uint8_t, 4>>& colors,
                            float defaultWidth) {
  if (g.getRepresentation() == SimTK::DecorativeGeometry::Hide) return;
  const Transform X_ID = calcX_ID(g);
  const Vec3 s = scaleOf(g);
  Batch b;
  b.kind = Batch::Kind::Lines;
  b.lit = false;
  b.size = g.getLineThickness() > 0 ? static_cast<float>(g.getLineThickness()) : defaultWidth;
  for (std::size_t i = 0; i < p_D.size(); ++i) {
    const Vec3 ps(p_D[i][0] * s[0], p_D[i][1] * s[1], p_D[i][2] * s[2]);
    const auto& c = colors[i / 2 < colors.size() ? i / 2 : colors.size() - 1];
    b.transparent = b.transparent || c[3] < 255;
    b.v.push_back(makeVertex(X_ID * ps, Vec3(0), c));
  }
  scene_.batches.push_back(std::move(b));
}

// ---- each geometry kind ------------------------------------------------------------------

void SceneBuilder::implementPointGeometry(const SimTK::DecorativePoint& g) {
  if (g.getRepresentation() == SimTK::DecorativeGeometry::Hide) return;
  const Transform X_ID = calcX_ID(g);
  const Vec3 s = scaleOf(g), p = g.getPoint();
  Batch b;
  b.kind = Batch::Kind::Points;
  b.lit = false;
  b.size = g.getLineThickness() > 0 ? 3.0f * static_cast<float>(g.getLineThickness())
                                    : options_.defaultPointSize;
  const auto c = colorOf(g, options_.defaultColor);
  b.transparent = c[3] < 255;
  b.v.push_back(makeVertex(X_ID * Vec3(p[0] * s[0], p[1] * s[1], p[2] * s[2]), Vec3(0), c));
  scene_.batches.push_back(std::move(b));
}

void SceneBuilder::implementLineGeometry(const SimTK::DecorativeLine& g) {
  addLines(g, {g.getPoint1(), g.getPoint2()}, {colorOf(g, options_.defaultColor)},
           options_.defaultLineWidth);
}

void SceneBuilder::implementBrickGeometry(const SimTK::DecorativeBrick& g) {
  addSurface(g, makeBrick(g.getHalfLengths()));
}

void SceneBuilder::implementCylinderGeometry(const SimTK::DecorativeCylinder& g) {
  addSurface(g, makeCylinderY(g.getRadius(), g.getHalfHeight(), g.getResolution()));
}

void SceneBuilder::implementCircleGeometry(const SimTK::DecorativeCircle& g) {
  addSurface(g, makeDisc(g.getRadius(), g.getResolution()));
}

void SceneBuilder::implementSphereGeometry(const SimTK::DecorativeSphere& g) {
  addSurface(g, makeSphere(g.getRadius(), g.getResolution()));
}

void SceneBuilder::implementEllipsoidGeometry(const SimTK::DecorativeEllipsoid& g) {
  LocalMesh m = makeSphere(1.0, g.getResolution());
  const Vec3 r = g.getRadii();
  for (Vec3& p : m.p) p = Vec3(p[0] * r[0], p[1] * r[1], p[2] * r[2]);
  for (Vec3& n : m.n) n = Vec3(n[0] / r[0], n[1] / r[1], n[2] / r[2]).normalize();
  addSurface(g, m);
}

void SceneBuilder::implementTorusGeometry(const SimTK::DecorativeTorus& g) {
  addSurface(g, makeTorus(g.getTorusRadius(), g.getTubeRadius(), g.getResolution()));
}

void SceneBuilder::implementConeGeometry(const SimTK::DecorativeCone& g) {
  addSurface(g, makeConeZ(g.getBaseRadius(), g.getHeight(), g.getResolution()),
             Transform(zTo(g.getDirection()), g.getOrigin()));
}

void SceneBuilder::implementArrowGeometry(const SimTK::DecorativeArrow& g) {
  const Vec3 a = g.getStartPoint(), b = g.getEndPoint();
  const double length = (b - a).norm();
  if (!(length > 0)) return;
  const SimTK::UnitVec3 dir(b - a);
  const double tip = std::clamp(g.getTipLength(), 0.0, length);
  const double shaft = length - tip;
  const SimTK::Rotation R = zTo(dir);
  // Shaft: with a line thickness set it is a line of that many pixels (Simbody's meaning
  // of line thickness); otherwise a cylinder of a tenth of the tip length in radius.
  if (shaft > 0 && g.getLineThickness() > 0) {
    addLines(g, {a, a + shaft * dir.asVec3()}, {colorOf(g, options_.defaultColor)},
             options_.defaultLineWidth);
  } else if (shaft > 0) {
    const SimTK::Mat33 rx(1, 0, 0, 0, 0, -1, 0, 1, 0);  // +90 deg about x: y -> z
    const SimTK::Rotation yToZ(rx, true);
    addSurface(g, makeCylinderY(0.1 * tip, 0.5 * shaft, g.getResolution()),
               Transform(R * yToZ, a + 0.5 * shaft * dir.asVec3()));
  }
  if (tip > 0)
    addSurface(g, makeConeZ(0.35 * tip, tip, g.getResolution()),
               Transform(R, a + shaft * dir.asVec3()));
}

void SceneBuilder::implementFrameGeometry(const SimTK::DecorativeFrame& g) {
  const double L = g.getAxisLength();
  const bool colored = g.getColor()[0] >= 0;
  const auto c = colorOf(g, options_.defaultColor);
  const std::uint8_t a = c[3];
  std::vector<std::array<std::uint8_t, 4>> colors =
      colored ? std::vector<std::array<std::uint8_t, 4>>{c, c, c}
              : std::vector<std::array<std::uint8_t, 4>>{
                    {230, 40, 40, a}, {40, 200, 40, a}, {60, 90, 255, a}};
  addLines(g, {Vec3(0), Vec3(L, 0, 0), Vec3(0), Vec3(0, L, 0), Vec3(0), Vec3(0, 0, L)}, colors,
           2.0f * options_.defaultLineWidth);
}

void SceneBuilder::implementTextGeometry(const SimTK::DecorativeText& g) {
  if (g.getRepresentation() == SimTK::DecorativeGeometry::Hide) return;
  if (g.getIsScreenText()) {
    scene_.screenText.push_back(g.getText());
    return;
  }
  const Vec3& c = g.getColor();
  const Rgb rgb = c[0] < 0 ? Rgb{1.0, 1.0, 1.0} : Rgb{c[0], c[1], c[2]};
  scene_.labels.push_back({calcX_ID(g).p(), g.getText(), rgb});
}

void SceneBuilder::addPolygonalMesh(const SimTK::DecorativeGeometry& g,
                                    const SimTK::PolygonalMesh& mesh) {
  LocalMesh m;
  const int nv = mesh.getNumVertices();
  m.p.resize(static_cast<std::size_t>(nv));
  m.n.assign(static_cast<std::size_t>(nv), Vec3(0));
  for (int i = 0; i < nv; ++i) m.p[static_cast<std::size_t>(i)] = mesh.getVertexPosition(i);
  for (int f = 0; f < mesh.getNumFaces(); ++f) {
    const int k = mesh.getNumVerticesForFace(f);
    const int v0 = mesh.getFaceVertex(f, 0);
    for (int j = 1; j + 1 < k; ++j) {  // fan triangulation of the (convex) polygon
      const std::array<int, 3> t{v0, mesh.getFaceVertex(f, j), mesh.getFaceVertex(f, j + 1)};
      m.tri.push_back(t);
      // Area-weighted vertex normals: the cross product's length is twice the area.
      const Vec3 n = (m.p[static_cast<std::size_t>(t[1])] - m.p[static_cast<std::size_t>(t[0])]) %
                     (m.p[static_cast<std::size_t>(t[2])] - m.p[static_cast<std::size_t>(t[0])]);
      for (int q : t) m.n[static_cast<std::size_t>(q)] += n;
    }
  }
  for (Vec3& n : m.n) {
    const double len = n.norm();
    n = len > 0 ? n / len : Vec3(0, 0, 1);
  }
  addSurface(g, m);
}

void SceneBuilder::implementMeshGeometry(const SimTK::DecorativeMesh& g) {
  addPolygonalMesh(g, g.getMesh());
}

void SceneBuilder::implementMeshFileGeometry(const SimTK::DecorativeMeshFile& g) {
  try {
    addPolygonalMesh(g, g.getMesh());
  } catch (const std::invalid_argument&) {
    throw;
  } catch (const std::exception& e) {
    throw sail::IoError("Renderer: DecorativeMeshFile '" + g.getMeshFile() +
                        "' cannot be loaded: " + e.what());
  }
}

void SceneBuilder::addColoredMesh(const ColoredMesh& mesh) {
  if (mesh.color.size() != mesh.p_I.size())
    throw sail::InputError("ColoredMesh: " + std::to_string(mesh.color.size()) + " colours for " +
                           std::to_string(mesh.p_I.size()) + " vertices; need one per vertex");
  if (!(mesh.opacity >= 0 && mesh.opacity <= 1))
    throw sail::InputError("ColoredMesh: opacity = " + sail::formatNumber(mesh.opacity) +
                           " outside [0, 1]");
  const int nv = static_cast<int>(mesh.p_I.size());
  std::vector<Vec3> n(mesh.p_I.size(), Vec3(0));
  for (const auto& t : mesh.triangles) {
    for (int q : t)
      if (q < 0 || q >= nv)
        throw sail::InputError("ColoredMesh: vertex index " + std::to_string(q) + " outside [0, " +
                               std::to_string(nv) + ")");
    const Vec3 fn =
        (mesh.p_I[static_cast<std::size_t>(t[1])] - mesh.p_I[static_cast<std::size_t>(t[0])]) %
        (mesh.p_I[static_cast<std::size_t>(t[2])] - mesh.p_I[static_cast<std::size_t>(t[0])]);
    for (int q : t) n[static_cast<std::size_t>(q)] += fn;
  }
  Batch b;
  b.transparent = mesh.opacity < 1;
  const std::uint8_t a = toByte(mesh.opacity);
  b.v.reserve(3 * mesh.triangles.size());
  for (const auto& t : mesh.triangles)
    for (int q : t) {
      const auto i = static_cast<std::size_t>(q);
      const double len = n[i].norm();
      const Rgb& c = mesh.color[i];
      b.v.push_back(makeVertex(mesh.p_I[i], len > 0 ? n[i] / len : Vec3(0, 0, 1),
                               {toByte(c[0]), toByte(c[1]), toByte(c[2]), a}));
    }
  if (!b.v.empty()) scene_.batches.push_back(std::move(b));
}

}  // namespace sail::detail
