// Geometry and loads of the scalloped sail family (docs/fem_model.md, "Two sail
// families").
#include "sail/fem_export/scallop.h"

#include <algorithm>
#include <cmath>

#include "sail/common/errors.h"
#include "sail/geometry/constants.h"

namespace sail {

namespace {

Eigen::Vector2d leftNormal(const Eigen::Vector2d& d) { return Eigen::Vector2d(-d.y(), d.x()); }

/// Signed angle from \p u to \p v in (-pi, pi].
double signedAngle(const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
  return std::atan2(u.x() * v.y() - u.y() * v.x(), u.dot(v));
}

}  // namespace

Eigen::Vector2d EdgeArc::point(double s) const {
  const Eigen::Vector2d ra = a - center, rb = b - center;
  const double phi = std::atan2(ra.y(), ra.x()) + s * signedAngle(ra, rb);
  if (s == 0) return a;
  if (s == 1) return b;
  return center + radius * Eigen::Vector2d(std::cos(phi), std::sin(phi));
}

Eigen::Vector2d EdgeArc::tangentAtStart() const {
  const Eigen::Vector2d ra = a - center;
  const double turn = signedAngle(ra, b - center) > 0 ? 1.0 : -1.0;
  return turn * leftNormal(ra) / radius;
}

Eigen::Vector2d EdgeArc::tangentAtEnd() const {
  const Eigen::Vector2d rb = b - center;
  const double turn = signedAngle(a - center, rb) > 0 ? 1.0 : -1.0;
  return -turn * leftNormal(rb) / radius;
}

EdgeArc makeEdgeArc(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double sag_ratio,
                    bool outer) {
  EdgeArc e;
  e.a = a;
  e.b = b;
  e.outer = outer;
  const Eigen::Vector2d d = b - a;
  e.chord = d.norm();
  e.sag = sag_ratio * e.chord;
  e.radius = (0.25 * e.chord * e.chord + e.sag * e.sag) / (2 * e.sag);
  e.half_angle = std::asin(std::min(1.0, 0.5 * e.chord / e.radius));
  // The membrane is to the left of a -> b; the arc sags into it, so its centre of curvature is
  // on the right, at R - sag from the arc's midpoint.
  e.center = 0.5 * (a + b) - (e.radius - e.sag) * leftNormal(d) / e.chord;
  return e;
}

std::array<EdgeArc, 3> calcQuadrantArcs(const SailDescription& sail) {
  const double L = sail.boomLength();
  const Eigen::Vector2d hub(0, 0), tip1(L, 0), tip2(0, L);
  const ScallopDescription& s = sail.scallop;
  return {makeEdgeArc(hub, tip1, s.boom_sag_ratio, false),
          makeEdgeArc(tip1, tip2, s.outer_sag_ratio, true),
          makeEdgeArc(tip2, hub, s.boom_sag_ratio, false)};
}

double calcScallopStress(const SailDescription& sail) {
  if (sail.scallop.cord_tension > 0)
    return sail.scallop.cord_tension / (sail.membrane.thickness * calcQuadrantArcs(sail)[1].radius);
  return sail.scallop.stress;
}

ScallopLoads calcScallopLoads(const SailDescription& sail) {
  const std::array<EdgeArc, 3> arcs = calcQuadrantArcs(sail);
  ScallopLoads l;
  l.stress = calcScallopStress(sail);
  const double st = l.stress * sail.membrane.thickness;
  l.outer_cord_tension = st * arcs[1].radius;
  l.boom_cord_tension = st * arcs[0].radius;
  // Tip 1: the outer cord and the cord beside boom 1 pull it along their tangents; quadrant 4
  // pulls it as the mirror image, so the boom takes twice the component along -d1.
  const Eigen::Vector2d pull = l.outer_cord_tension * arcs[1].tangentAtStart() +
                               l.boom_cord_tension * arcs[0].tangentAtEnd();
  l.boom_compression = 2 * pull.dot(Eigen::Vector2d(-1, 0));
  const double L = sail.boomLength();
  l.euler_load_free_tip =
      kPi * kPi * sail.boom.youngs_modulus * sail.boom.second_moment / (4 * L * L);
  l.tip_corner_angle = 0.25 * kPi - arcs[0].half_angle - arcs[1].half_angle;
  l.hub_corner_angle = 0.5 * kPi - 2 * arcs[0].half_angle;
  double segments = 0;
  for (const EdgeArc& e : arcs)
    segments += 0.5 * e.radius * e.radius * (2 * e.half_angle - std::sin(2 * e.half_angle));
  l.membrane_area = 4 * (0.5 * L * L - segments);
  return l;
}

int calcArcSegments(const EdgeArc& arc, double h) {
  int n = std::max(2, static_cast<int>(std::ceil(arc.length() / h - 1e-9)));
  return n % 2 ? n + 1 : n;
}

}  // namespace sail
