#pragma once
/// \file scallop.h
/// Geometry and mesh of the scalloped sail family (docs/fem_model.md, "Two sail families"):
/// each membrane quadrant (hub, tip j, tip j+1) is bounded by three circular arcs through its
/// corners, each sagging into the membrane, and each arc carries an edge cord. Under a uniform
/// isotropic membrane stress sigma a cord of radius R has tension T = sigma t R (its curvature
/// turns T into sigma t per length, the membrane's edge traction), which is an exact
/// equilibrium; the corners take the two cord tensions that meet there.
///
/// Coordinates are B's x1-x2 plane (docs/frames.md). Quadrant 1 has the corners hub (0, 0),
/// tip 1 (L_b, 0) and tip 2 (0, L_b); quadrant j is quadrant 1 turned by (j - 1) 90 degrees
/// about x3, which is how the mesh is made C4-symmetric.

#include <Eigen/Core>
#include <array>
#include <vector>

#include "sail/fem_export/sail_description.h"

namespace sail {

/// A circular-arc edge from corner a to corner b that sags to the left of a -> b (into the
/// quadrant, whose corners run counter-clockwise).
struct EdgeArc {
  Eigen::Vector2d a = Eigen::Vector2d::Zero();       ///< [m] start corner
  Eigen::Vector2d b = Eigen::Vector2d::Zero();       ///< [m] end corner
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  ///< [m] centre of curvature (outside)
  double chord = 0;                                  ///< [m] |b - a|
  double sag = 0;         ///< [m] depth of the arc below the chord's midpoint
  double radius = 0;      ///< [m] R = (chord^2 / 4 + sag^2) / (2 sag)
  double half_angle = 0;  ///< [rad] half the arc's opening angle: the angle between the chord
                          ///< and the arc's tangent at either corner
  bool outer = false;     ///< the tip-to-tip edge (else beside a boom)

  /// [m] arc length R * 2 half_angle.
  double length() const { return 2 * radius * half_angle; }
  /// Point at parameter s in [0, 1] along the arc (a at 0, b at 1, equal angles).
  Eigen::Vector2d point(double s) const;
  /// Unit tangent of the arc at corner a pointing along the arc (into the edge).
  Eigen::Vector2d tangentAtStart() const;
  /// Unit tangent of the arc at corner b pointing back along the arc.
  Eigen::Vector2d tangentAtEnd() const;
};

/// The arc from \p a to \p b with sag sag_ratio x chord, to the left of a -> b.
EdgeArc makeEdgeArc(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double sag_ratio,
                    bool outer);

/// The three arcs of quadrant 1: hub -> tip 1 (beside boom 1), tip 1 -> tip 2 (outer),
/// tip 2 -> hub (beside boom 2).
std::array<EdgeArc, 3> calcQuadrantArcs(const SailDescription& sail);

/// [Pa] the uniform membrane stress sigma: scallop.stress, or scallop.cord_tension / (t R_outer).
double calcScallopStress(const SailDescription& sail);

/// What the exact (continuous) scalloped equilibrium puts on the structure.
struct ScallopLoads {
  double stress = 0;               ///< [Pa] sigma
  double outer_cord_tension = 0;   ///< [N] sigma t R of the outer arcs
  double boom_cord_tension = 0;    ///< [N] sigma t R of the arcs beside the booms
  double boom_compression = 0;     ///< [N] axial force in each boom at its tip (> 0: compression)
  double euler_load_free_tip = 0;  ///< [N] pi^2 E I / (4 L_b^2)
  double tip_corner_angle = 0;     ///< [rad] membrane angle left at a tip: pi/4 - both half angles
  double hub_corner_angle = 0;     ///< [rad] membrane angle left at the hub: pi/2 - 2 half angles
  double membrane_area = 0;        ///< [m^2] all four quadrants (triangles minus segments)
};

/// The loads of the exact solution (cord tensions, boom compression from the four cords that
/// meet at each tip) and the corner angles and area of the scalloped quadrants.
ScallopLoads calcScallopLoads(const SailDescription& sail);

/// Smallest membrane angle left at a corner (both arcs leave it into the membrane) [rad].
inline constexpr double kMinScallopCornerAngle = 5.0 * 3.14159265358979323846 / 180.0;

/// A gmsh mesh of quadrant 1.
struct QuadrantMesh {
  std::vector<Eigen::Vector2d> nodes;         ///< [m]
  std::vector<std::array<int, 3>> triangles;  ///< counter-clockwise
  std::array<int, 3> corner{};                ///< node of the hub, tip 1, tip 2
  /// Per arc of calcQuadrantArcs: its nodes from corner a to corner b (both included), on the
  /// circle at equal angles (so equal chords), an even number of segments.
  std::array<std::vector<int>, 3> arc_nodes;
};

/// Number of segments gmsh puts on an arc for element size \p h: ceil(length / h), at least 2,
/// rounded up to an even number (the outer arc then has a node at its middle, the point s1).
int calcArcSegments(const EdgeArc& arc, double h);

/// Unstructured triangles of quadrant 1 at target size membrane.element_size (gmsh's
/// Frontal-Delaunay on one thread: the same description gives the same mesh, node for node).
/// The arcs are divided as calcArcSegments says. Throws NumericalError if gmsh fails.
QuadrantMesh meshScallopedQuadrant(const SailDescription& sail);

}  // namespace sail
