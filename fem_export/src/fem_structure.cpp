#include "sail/fem_export/fem_structure.h"

#include <Eigen/Geometry>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "sail/common/errors.h"
#include "sail/common/files.h"

namespace sail {

int FeStructure::addNode(const Eigen::Vector3d& p_B, bool rotations) {
  positions_.push_back(p_B);
  num_dofs_ += rotations ? 6 : 3;
  first_dof_.push_back(num_dofs_);
  return numNodes() - 1;
}

void FeStructure::addBeam(const BeamElement& e) {
  if (e.n1 < 0 || e.n2 < 0 || e.n1 >= numNodes() || e.n2 >= numNodes() || !hasRotations(e.n1) ||
      !hasRotations(e.n2))
    throw sail::InputError("FeStructure::addBeam: nodes must exist and have rotations");
  beams_.push_back(e);
}

void FeStructure::addMembrane(const MembraneElement& e) {
  for (int a = 0; a < 3; ++a)
    if (e.n[a] < 0 || e.n[a] >= numNodes())
      throw sail::InputError("FeStructure::addMembrane: node index out of range");
  membranes_.push_back(e);
}

void FeStructure::addPointMass(const PointMass& m) {
  if (m.node < 0 || m.node >= numNodes())
    throw sail::InputError("FeStructure::addPointMass: node index out of range");
  if (!m.inertia.isZero() && !hasRotations(m.node))
    throw sail::InputError("FeStructure::addPointMass: inertia on a node without rotations");
  masses_.push_back(m);
}

void FeStructure::addCable(const CableElement& e) {
  if (e.n1 < 0 || e.n2 < 0 || e.n1 >= numNodes() || e.n2 >= numNodes() || e.n1 == e.n2)
    throw sail::InputError("FeStructure::addCable: nodes must exist and differ");
  cables_.push_back(e);
}

namespace {

using Triplets = std::vector<Eigen::Triplet<double>>;

CstGeometry geometryOf(const FeStructure& s, const MembraneElement& e) {
  return calcCstGeometry(s.position(e.n[0]).head<2>(), s.position(e.n[1]).head<2>(),
                         s.position(e.n[2]).head<2>());
}

void addBeamMatrix(const FeStructure& s, const BeamElement& e, const Matrix12d& k_local,
                   Triplets& out) {
  const Matrix12d T = calcBeamTransform(s.position(e.n1), s.position(e.n2), e.z_hint);
  const Matrix12d k = T.transpose() * k_local * T;
  int dofs[12];
  for (int c = 0; c < 6; ++c) {
    dofs[c] = s.dof(e.n1, c);
    dofs[6 + c] = s.dof(e.n2, c);
  }
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 12; ++j)
      if (k(i, j) != 0.0) out.emplace_back(dofs[i], dofs[j], k(i, j));
}

/// Adds a cable's 6x6 matrix on the translations of its two nodes.
void addCableMatrix(const FeStructure& s, const CableElement& e, const Matrix6d& k, Triplets& out) {
  int dofs[6];
  for (int c = 0; c < 3; ++c) {
    dofs[c] = s.dof(e.n1, c);
    dofs[3 + c] = s.dof(e.n2, c);
  }
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      if (k(i, j) != 0.0) out.emplace_back(dofs[i], dofs[j], k(i, j));
}

/// Adds a 3x3 node-by-node matrix to translation component c of the three nodes.
void addPerComponent(const FeStructure& s, const MembraneElement& e, const Eigen::Matrix3d& m,
                     int c, Triplets& out) {
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) out.emplace_back(s.dof(e.n[a], c), s.dof(e.n[b], c), m(a, b));
}

}  // namespace

SparseMatrixd FeStructure::assembleStiffness(const Parts& parts) const {
  Triplets trip;
  trip.reserve(144 * beams_.size() + 63 * membranes_.size());
  for (const BeamElement& e : beams_) {
    const double L = (position(e.n2) - position(e.n1)).norm();
    Matrix12d k = Matrix12d::Zero();
    if (parts.elastic) k += calcBeamStiffnessLocal(L, e.section);
    if (parts.geometric) k += calcBeamGeometricStiffnessLocal(L, e.axial_force, e.section);
    addBeamMatrix(*this, e, k, trip);
  }
  for (const MembraneElement& e : membranes_) {
    const CstGeometry g = geometryOf(*this, e);
    if (parts.elastic) {
      const Matrix6d k = calcCstStiffness(g, e.E, e.nu, e.t);
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
          for (int i = 0; i < 2; ++i)
            for (int j = 0; j < 2; ++j)
              trip.emplace_back(dof(e.n[a], i), dof(e.n[b], j), k(2 * a + i, 2 * b + j));
    }
    if (parts.geometric) {
      const Eigen::Matrix2d sig = parts.tension_field ? calcTensionFieldStress(e.sigma0) : e.sigma0;
      const Eigen::Matrix3d kg = calcCstGeometricStiffness(g, e.t, sig);
      for (int c = 0; c < 3; ++c) addPerComponent(*this, e, kg, c, trip);
    }
  }
  for (const CableElement& e : cables_) {
    const Eigen::Vector3d d = position(e.n2) - position(e.n1);
    const double L = d.norm();
    const Matrix6d k = calcCableStiffness(L, parts.elastic ? e.EA : 0.0,
                                          parts.geometric ? e.tension : 0.0, d / L, e.sliding);
    addCableMatrix(*this, e, k, trip);
  }
  SparseMatrixd K(num_dofs_, num_dofs_);
  K.setFromTriplets(trip.begin(), trip.end());
  K.makeCompressed();
  return K;
}

SparseMatrixd FeStructure::assembleMass(bool membrane_one_point) const {
  Triplets trip;
  trip.reserve(144 * beams_.size() + 27 * membranes_.size() + 12 * masses_.size());
  for (const BeamElement& e : beams_) {
    const double L = (position(e.n2) - position(e.n1)).norm();
    addBeamMatrix(*this, e, calcBeamMassLocal(L, e.section), trip);
  }
  for (const MembraneElement& e : membranes_) {
    const CstGeometry g = geometryOf(*this, e);
    const Eigen::Matrix3d m = membrane_one_point
                                  ? Eigen::Matrix3d::Constant(e.rho * e.t * g.area / 9.0)
                                  : calcCstMass(g, e.rho, e.t);
    for (int c = 0; c < 3; ++c) addPerComponent(*this, e, m, c, trip);
  }
  for (const CableElement& e : cables_)
    addCableMatrix(*this, e, calcCableMass((position(e.n2) - position(e.n1)).norm(), e.mu), trip);
  for (const PointMass& pm : masses_) {
    for (int c = 0; c < 3; ++c) trip.emplace_back(dof(pm.node, c), dof(pm.node, c), pm.mass);
    if (hasRotations(pm.node))
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          if (pm.inertia(i, j) != 0.0)
            trip.emplace_back(dof(pm.node, 3 + i), dof(pm.node, 3 + j), pm.inertia(i, j));
  }
  SparseMatrixd M(num_dofs_, num_dofs_);
  M.setFromTriplets(trip.begin(), trip.end());
  M.makeCompressed();
  return M;
}

Eigen::MatrixXd FeStructure::calcRigidModes(const Eigen::Vector3d& p_ref_B) const {
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(num_dofs_, 6);
  for (int n = 0; n < numNodes(); ++n) {
    const Eigen::Vector3d r = position(n) - p_ref_B;
    for (int k = 0; k < 3; ++k) {
      R(dof(n, k), k) = 1.0;
      const Eigen::Vector3d u = Eigen::Vector3d::Unit(k).cross(r);
      for (int c = 0; c < 3; ++c) R(dof(n, c), 3 + k) = u[c];
      if (hasRotations(n)) R(dof(n, 3 + k), 3 + k) = 1.0;
    }
  }
  return R;
}

void writeMatrixMarket(const SparseMatrixd& A, const std::string& path) {
  long nnz = 0;
  for (int k = 0; k < A.outerSize(); ++k)
    for (SparseMatrixd::InnerIterator it(A, k); it; ++it)
      if (it.row() >= it.col()) ++nnz;
  std::string text = "%%MatrixMarket matrix coordinate real symmetric\n" +
                     std::to_string(A.rows()) + " " + std::to_string(A.cols()) + " " +
                     std::to_string(nnz) + "\n";
  char line[96];
  for (int k = 0; k < A.outerSize(); ++k)
    for (SparseMatrixd::InnerIterator it(A, k); it; ++it)
      if (it.row() >= it.col()) {
        std::snprintf(line, sizeof line, "%ld %ld %.17g\n", static_cast<long>(it.row() + 1),
                      static_cast<long>(it.col() + 1), it.value());
        text += line;
      }
  writeFileAtomically(path, text, "the Matrix Market file");
}

}  // namespace sail
