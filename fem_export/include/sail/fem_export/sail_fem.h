#pragma once
/// \file sail_fem.h
/// The pre-stressed finite-element model of a square sail with four booms, four triangular
/// membrane quadrants, a hub and four tip vanes (docs/theory.md section 4 and 5).
///
/// Geometry in B (origin at the hub, which is the CM of the undeformed symmetric sail): boom i
/// runs from the hub along d_i (d1 = +x1, d2 = +x2, d3 = -x1, d4 = -x2) to its tip at L_b d_i;
/// quadrant j is the triangle (hub, tip j, tip j+1).

#include <Eigen/Core>
#include <array>
#include <utility>
#include <vector>

#include "sail/fem_export/fem_structure.h"
#include "sail/fem_export/sail_description.h"

namespace sail {

/// A point of the mesh as a weighted sum of nodes (a node, or an edge midpoint).
using NodeCombination = std::vector<std::pair<int, double>>;

/// Pre-stress results (docs/theory.md section 5, "Pre-stress procedure").
struct PrestressReport {
  double c = 0;                          ///< [N/m] corner-force scale: F_k = c (v_k - centroid)
  std::array<double, 3> corner_force{};  ///< [N] |F_k| on quadrant 1: hub, tip 1, tip 2
  Eigen::Matrix2d centroid_stress = Eigen::Matrix2d::Zero();  ///< [Pa] quadrant 1, B axes
  double centroid_von_mises =
      0;  ///< [Pa] von Mises of centroid_stress (= target unless corner_force_scale is set)
  int centroid_elements = 0;                 ///< elements averaged for the centroid stress
  std::array<double, 4> boom_axial_force{};  ///< [N] mean axial force per boom (< 0: compression)
  double euler_load_free_tip = 0;            ///< [N] pi^2 E I / (4 L_b^2)
  double compressive_fraction = 0;           ///< fraction of membrane elements with sigma_min < 0
  double compressive_over_10pct = 0;         ///< fraction with sigma_min < -0.1 * target
  double min_principal_ratio = 0;            ///< min over elements of sigma_min / target
  double cord_tension_min = 0;  ///< [N] smallest edge-cord element tension (0: no cords;
                                ///< each cord's mean tension is edge_cord.tension)
  double cord_tension_max = 0;  ///< [N] largest edge-cord element tension (0: no cords)
  // Scalloped family (sail.scalloped()): the imposed uniform state and its exact values.
  double membrane_stress = 0;           ///< [Pa] sigma imposed in every membrane element
  double outer_cord_tension_exact = 0;  ///< [N] sigma t R of the outer arcs (continuous arc)
  double boom_cord_tension_exact = 0;   ///< [N] sigma t R of the arcs beside the booms
  double boom_compression_exact = 0;    ///< [N] each boom's compression from the exact cords
  /// [-] largest nodal force imbalance of membrane plus cords away from the corners, over
  /// sigma t times the mean arc segment (0 for an exact discrete equilibrium, up to round-off)
  double equilibrium_residual = 0;
};

/// The assembled sail model and the bookkeeping needed to export it.
struct SailFem {
  SailDescription sail;
  FeStructure structure;
  double boom_length = 0;                    ///< [m] L_b
  int hub_node = 0;                          ///< node index of the hub
  std::array<int, 4> tip_node{};             ///< node index of boom tip i
  std::array<Eigen::Vector3d, 4> boom_dir;   ///< d_i
  std::vector<std::vector<int>> boom_nodes;  ///< per boom: hub, ..., tip
  std::vector<int> node_boom;  ///< per node: boom 1..4, 0 for the hub, -j for quadrant j
  std::vector<std::array<int, 3>> triangles;      ///< membrane elements' nodes
  std::vector<int> triangle_quadrant;             ///< 1..4
  std::vector<std::array<int, 2>> boom_segments;  ///< beam elements' nodes
  /// Edge cords (sail.edge_cord): per cable element of structure.cables(), its quadrant 1..4
  /// and the corner nodes its cord runs between (the corners take the cord tension).
  std::vector<int> cord_quadrant;
  std::vector<std::array<int, 2>> cord_ends;
  /// [N] per cable element, the pre-tension T0 of its cord: the cord's element tensions are
  /// T0 plus what the corner loads add, and their mean is edge_cord.tension. The corners (and
  /// so the booms) take T0 along each cord.
  std::vector<double> cord_pretension;
  /// Scalloped family: per cable element, which arc of its quadrant it lies on (0: beside
  /// the quadrant's first boom, 1: outer, 2: beside its second boom); empty otherwise.
  std::vector<int> cord_arc;
  /// The point s1: the middle of quadrant 1's outer edge, (L_b/2, L_b/2, 0) for straight edges,
  /// the middle of the outer arc (on its cord) for scalloped ones.
  NodeCombination probe_s1;
  Eigen::Vector3d p_s1_B = Eigen::Vector3d::Zero();
  double membrane_area = 0;  ///< [m^2]
  PrestressReport prestress;
};

/// Builds the mesh, computes the pre-stress (both static problems of docs/theory.md section 5)
/// and fills the structure's elements with it. With edge cords (docs/fem_validation.md) the
/// cords are truss elements on the quadrant edge nodes: in step 1 they stiffen the in-plane
/// problem (a cord pre-tensioned to T along a straight edge is self-equilibrated with the
/// corner reactions T along the edge, so T itself strains nothing), their tension is T plus
/// what the corner loads add, and in step 2 the booms also carry the cord tensions.
/// Scalloped sails (sail.scalloped(), docs/fem_model.md): quadrant 1 meshed by gmsh and turned
/// into the other three; the pre-stress is imposed, not solved: sigma I in every membrane
/// element and, on each arc segment, the tension that balances the membrane's nodal forces
/// exactly (sigma t R cos(theta/2) for equal chords of angle theta); the corners take what the
/// membrane and cords pull with, and the booms carry it (step 2 as for straight edges).
/// Throws InputError on a bad sail.
SailFem buildSailFem(const SailDescription& sail);

}  // namespace sail
