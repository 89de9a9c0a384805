#pragma once
/// \file fem_structure.h
/// A small linear finite-element structure: nodes with 3 (translation) or 6 (translation and
/// rotation) DOFs, beam and membrane elements carrying their pre-stress, point masses; sparse
/// assembly of K = K_E + K_sigma and M (docs/theory.md section 5). Nodes are shared between
/// elements by index, which is how the five-point connection is made: a membrane corner *is*
/// the hub or boom-tip node and uses only its translations (DOF mapping, no penalty).

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <string>
#include <vector>

#include "sail/fem_export/fem_elements.h"

namespace sail {

using SparseMatrixd = Eigen::SparseMatrix<double>;

/// Beam element between two nodes that both have rotations.
struct BeamElement {
  int n1 = 0, n2 = 0;               ///< node indices
  BeamSection section;              ///< section and material
  double axial_force = 0;           ///< [N] pre-stress axial force N (tension > 0)
  Eigen::Vector3d z_hint{0, 0, 1};  ///< direction that fixes the local z axis
};

/// Membrane triangle in the x1-x2 plane (counter-clockwise about +x3).
struct MembraneElement {
  int n[3] = {0, 0, 0};                              ///< node indices
  double E = 0;                                      ///< [Pa] Young's modulus
  double nu = 0;                                     ///< [-] Poisson's ratio
  double t = 0;                                      ///< [m] thickness
  double rho = 0;                                    ///< [kg/m^3] density
  Eigen::Matrix2d sigma0 = Eigen::Matrix2d::Zero();  ///< [Pa] pre-stress in B x1-x2 axes
};

/// Pre-tensioned cable between two nodes (their translations; either may have rotations).
struct CableElement {
  int n1 = 0, n2 = 0;    ///< node indices
  double EA = 0;         ///< [N] axial stiffness E A
  double mu = 0;         ///< [kg/m] mass per length rho A
  double tension = 0;    ///< [N] pre-stress tension N (> 0)
  bool sliding = false;  ///< geometric stiffness transverse only (calcCableStiffness)
};

/// Lumped mass (and rotational inertia, for nodes with rotations) at a node.
struct PointMass {
  int node = 0;
  double mass = 0;                                    ///< [kg]
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  ///< [kg m^2] about the node, B axes
};

/// The structure. DOFs are numbered node by node in the order nodes were added.
class FeStructure {
 public:
  /// Adds a node at \p p_B [m]; \p rotations gives it 6 DOFs instead of 3. Returns its index.
  int addNode(const Eigen::Vector3d& p_B, bool rotations);
  void addBeam(const BeamElement& e);
  void addMembrane(const MembraneElement& e);
  void addPointMass(const PointMass& m);
  void addCable(const CableElement& e);

  int numNodes() const { return static_cast<int>(positions_.size()); }
  int numDofs() const { return num_dofs_; }
  const Eigen::Vector3d& position(int node) const { return positions_[node]; }
  bool hasRotations(int node) const { return first_dof_[node + 1] - first_dof_[node] == 6; }
  /// Global DOF of component \p c (0..2 translation, 3..5 rotation) of \p node.
  int dof(int node, int c) const { return first_dof_[node] + c; }

  const std::vector<BeamElement>& beams() const { return beams_; }
  std::vector<BeamElement>& updBeams() { return beams_; }
  const std::vector<MembraneElement>& membranes() const { return membranes_; }
  std::vector<MembraneElement>& updMembranes() { return membranes_; }
  const std::vector<PointMass>& pointMasses() const { return masses_; }
  const std::vector<CableElement>& cables() const { return cables_; }
  std::vector<CableElement>& updCables() { return cables_; }

  /// Which stiffness parts to assemble.
  struct Parts {
    bool elastic = true;         ///< K_E (beams, membrane in-plane)
    bool geometric = true;       ///< K_sigma (beam axial force, membrane pre-stress, cable tension)
    bool tension_field = false;  ///< use calcTensionFieldStress(sigma0) in K_sigma
  };
  /// Stiffness [N/m, N, N m] (full symmetric storage).
  SparseMatrixd assembleStiffness(const Parts& parts) const;
  SparseMatrixd assembleStiffness() const { return assembleStiffness(Parts{}); }
  /// Consistent mass plus point masses [kg, kg m, kg m^2] (full symmetric storage).
  /// \p membrane_one_point: membrane mass integrated at the centroid only, rho t A / 9 in every
  /// entry (the mass matrix of CalculiX's M3D3; docs/fem_validation.md), for comparisons.
  SparseMatrixd assembleMass(bool membrane_one_point = false) const;

  /// The six rigid-body modes about \p p_ref_B (columns: translation x1, x2, x3, rotation
  /// about x1, x2, x3 through p_ref), n_dofs x 6, exact (not normalised).
  Eigen::MatrixXd calcRigidModes(const Eigen::Vector3d& p_ref_B) const;

 private:
  std::vector<Eigen::Vector3d> positions_;
  std::vector<int> first_dof_{0};
  int num_dofs_ = 0;
  std::vector<BeamElement> beams_;
  std::vector<MembraneElement> membranes_;
  std::vector<PointMass> masses_;
  std::vector<CableElement> cables_;
};

/// Writes a symmetric sparse matrix in Matrix Market coordinate format ("symmetric", lower
/// triangle, 1-based). Throws sail::IoError on I/O failure.
void writeMatrixMarket(const SparseMatrixd& A, const std::string& path);

}  // namespace sail
