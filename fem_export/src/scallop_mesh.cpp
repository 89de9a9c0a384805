// The gmsh mesh of a scalloped quadrant (docs/fem_model.md, "Two sail families"). Apart from
// the analytic geometry (scallop.cpp), so that what parses sail descriptions needs no gmsh.
#include <gmsh.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>

#include "sail/common/errors.h"
#include "sail/fem_export/scallop.h"

namespace sail {

namespace {

/// Signed angle from \p u to \p v in (-pi, pi].
double signedAngle(const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
  return std::atan2(u.x() * v.y() - u.y() * v.x(), u.dot(v));
}

/// gmsh keeps global state: one mesh at a time in this process.
std::mutex& gmshMutex() {
  static std::mutex m;
  return m;
}

/// Closes the gmsh session however the meshing ends.
struct GmshSession {
  GmshSession() {
    gmsh::initialize(0, nullptr, false);
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::option::setNumber("General.NumThreads", 1);
    gmsh::option::setNumber("Mesh.Algorithm", 6);  // Frontal-Delaunay
    gmsh::option::setNumber("Mesh.RandomFactor", 1e-9);
    gmsh::model::add("scalloped_quadrant");
  }
  ~GmshSession() { gmsh::finalize(); }
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;
};

/// Builds the quadrant's three arcs in gmsh's built-in kernel; returns the curve tags.
std::array<int, 3> addQuadrantGeometry(const std::array<EdgeArc, 3>& arcs, double h) {
  namespace geo = gmsh::model::geo;
  std::array<int, 3> corner{};
  for (int k = 0; k < 3; ++k) corner[k] = geo::addPoint(arcs[k].a.x(), arcs[k].a.y(), 0, h);
  std::array<int, 3> curve{};
  for (int k = 0; k < 3; ++k) {
    const int c = geo::addPoint(arcs[k].center.x(), arcs[k].center.y(), 0, h);
    curve[k] = geo::addCircleArc(corner[k], c, corner[(k + 1) % 3]);
    geo::mesh::setTransfiniteCurve(curve[k], calcArcSegments(arcs[k], h) + 1);
  }
  const int loop = geo::addCurveLoop({curve[0], curve[1], curve[2]});
  geo::addPlaneSurface({loop});
  geo::synchronize();
  return curve;
}

/// The mesh gmsh made, renumbered 0.. in gmsh's node order; arc nodes placed exactly on the
/// circles at equal angles (gmsh puts them there to round-off; exact equal chords make the
/// discrete cord equilibrium exact).
QuadrantMesh readQuadrantMesh(const std::array<EdgeArc, 3>& arcs, const std::array<int, 3>& curve) {
  QuadrantMesh q;
  std::vector<std::size_t> tags, etags, enodes;
  std::vector<double> xyz, param;
  gmsh::model::mesh::getNodes(tags, xyz, param, -1, -1, false, false);
  gmsh::model::mesh::getElementsByType(2, etags, enodes);
  // Only the nodes of triangles (the arcs' centre points are geometry, not membrane).
  std::map<std::size_t, int> index;
  for (std::size_t t : enodes) index.emplace(t, -1);
  for (std::size_t i = 0; i < tags.size(); ++i) {
    auto it = index.find(tags[i]);
    if (it == index.end()) continue;
    it->second = static_cast<int>(q.nodes.size());
    q.nodes.emplace_back(xyz[3 * i], xyz[3 * i + 1]);
  }
  auto nearest = [&](const Eigen::Vector2d& p) {
    int best = 0;
    for (int i = 1; i < static_cast<int>(q.nodes.size()); ++i)
      if ((q.nodes[i] - p).squaredNorm() < (q.nodes[best] - p).squaredNorm()) best = i;
    return best;
  };
  for (int k = 0; k < 3; ++k) q.corner[k] = nearest(arcs[k].a);
  for (int k = 0; k < 3; ++k) {
    std::vector<std::size_t> ctags;
    gmsh::model::mesh::getNodes(ctags, xyz, param, 1, curve[k], false, false);
    std::vector<std::pair<double, int>> along;  // (angle from a, node)
    for (std::size_t t : ctags) {
      const int n = index.at(t);
      along.emplace_back(
          std::abs(signedAngle(arcs[k].a - arcs[k].center, q.nodes[n] - arcs[k].center)), n);
    }
    std::sort(along.begin(), along.end());
    const int segs = static_cast<int>(along.size()) + 1;
    q.arc_nodes[k].push_back(q.corner[k]);
    for (int i = 0; i < segs - 1; ++i) {
      q.nodes[along[i].second] = arcs[k].point(double(i + 1) / segs);
      q.arc_nodes[k].push_back(along[i].second);
    }
    q.arc_nodes[k].push_back(q.corner[(k + 1) % 3]);
  }
  for (int k = 0; k < 3; ++k) q.nodes[q.corner[k]] = arcs[k].a;
  for (std::size_t e = 0; e < etags.size(); ++e) {
    std::array<int, 3> t{index.at(enodes[3 * e]), index.at(enodes[3 * e + 1]),
                         index.at(enodes[3 * e + 2])};
    const Eigen::Vector2d u = q.nodes[t[1]] - q.nodes[t[0]], v = q.nodes[t[2]] - q.nodes[t[0]];
    if (u.x() * v.y() - u.y() * v.x() < 0) std::swap(t[1], t[2]);
    q.triangles.push_back(t);
  }
  return q;
}

}  // namespace

QuadrantMesh meshScallopedQuadrant(const SailDescription& sail) {
  const std::array<EdgeArc, 3> arcs = calcQuadrantArcs(sail);
  const double h = sail.membrane.element_size;
  std::lock_guard<std::mutex> lock(gmshMutex());
  QuadrantMesh q;
  try {
    GmshSession session;
    const std::array<int, 3> curve = addQuadrantGeometry(arcs, h);
    gmsh::option::setNumber("Mesh.MeshSizeMax", h);
    gmsh::option::setNumber("Mesh.MeshSizeFromPoints", 1);
    gmsh::model::mesh::generate(2);
    q = readQuadrantMesh(arcs, curve);
  } catch (const std::exception& e) {
    throw NumericalError(sail.source_file +
                         ": gmsh could not mesh the scalloped quadrant at "
                         "membrane.element_size = " +
                         formatNumber(h) + " m: " + e.what());
  }
  if (q.triangles.empty())
    throw NumericalError(sail.source_file +
                         ": gmsh made no triangles for the scalloped quadrant "
                         "at membrane.element_size = " +
                         formatNumber(h) + " m");
  return q;
}

}  // namespace sail
