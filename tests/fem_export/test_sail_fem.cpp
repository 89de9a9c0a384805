// The paper sail's mesh, pre-stress, mass and inertia (docs/theory.md section 4, 5 and 9).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <set>

#include "sail/fem_export/fem_modal.h"
#include "sail/fem_export/sail_fem.h"

namespace {

const sail::SailFem& paperSail() {
  static const sail::SailFem fem = sail::buildSailFem(sail::SailDescription{});
  return fem;
}

TEST(SailFem, MeshCounts) {
  const sail::SailFem& f = paperSail();
  // 900 triangles and 496 nodes per quadrant; 30 elements per boom (31 nodes incl. hub).
  EXPECT_EQ(f.triangles.size(), 4u * 900u);
  EXPECT_EQ(f.boom_segments.size(), 4u * 30u);
  EXPECT_EQ(f.structure.numNodes(), 1 + 4 * 30 + 4 * (496 - 3));
  EXPECT_EQ(f.structure.numDofs(), 6 * (1 + 4 * 30) + 3 * 4 * (496 - 3));
  for (int q = 1; q <= 4; ++q) {
    std::set<int> nodes;
    for (size_t t = 0; t < f.triangles.size(); ++t)
      if (f.triangle_quadrant[t] == q) nodes.insert(f.triangles[t].begin(), f.triangles[t].end());
    EXPECT_EQ(nodes.size(), 496u) << "quadrant " << q;
    // Five-point connection: the only beam nodes a quadrant touches are its three corners.
    int beam_nodes = 0;
    for (int n : nodes) beam_nodes += f.structure.hasRotations(n);
    EXPECT_EQ(beam_nodes, 3) << "quadrant " << q;
    EXPECT_TRUE(nodes.count(f.hub_node));
    EXPECT_TRUE(nodes.count(f.tip_node[q - 1]));
    EXPECT_TRUE(nodes.count(f.tip_node[q % 4]));
  }
  EXPECT_NEAR(f.membrane_area, 4 * 5625.0, 1e-8);
  // s1 is a mesh node at (L_b/2, L_b/2, 0).
  ASSERT_EQ(f.probe_s1.size(), 1u);
  EXPECT_LT((f.p_s1_B - Eigen::Vector3d(f.boom_length / 2, f.boom_length / 2, 0)).norm(), 1e-12);
  EXPECT_NEAR(f.structure.position(f.tip_node[2]).x(), -150 / std::sqrt(2.0), 1e-12);
}

TEST(SailFem, OddDivisionsInterpolateS1AndUseContainingElement) {
  sail::SailDescription s;
  s.membrane.divisions = 7;
  s.boom.elements = 5;
  const sail::SailFem f = sail::buildSailFem(s);
  ASSERT_EQ(f.probe_s1.size(), 2u);
  EXPECT_LT((f.p_s1_B - Eigen::Vector3d(f.boom_length / 2, f.boom_length / 2, 0)).norm(), 1e-12);
  EXPECT_EQ(f.prestress.centroid_elements, 1);
  EXPECT_NEAR(f.prestress.centroid_von_mises, 6895.0, 1e-9 * 6895);
}

TEST(SailFem, PrestressFigures) {
  const sail::PrestressReport& p = paperSail().prestress;
  const double L = paperSail().boom_length;
  // Centroid von Mises equals the target by construction; six elements share the node.
  EXPECT_NEAR(p.centroid_von_mises, 6895.0, 1e-9 * 6895);
  EXPECT_EQ(p.centroid_elements, 6);
  // The CST prototype of docs/theory.md section 5 gave c = 0.0146 N/m, 0.73 N and 1.15 N.
  EXPECT_NEAR(p.c, 0.0146, 0.0146 * 5e-3);
  EXPECT_NEAR(p.corner_force[0], 0.73, 0.73 * 5e-3);
  EXPECT_NEAR(p.corner_force[1], 1.15, 1.15 * 5e-3);
  EXPECT_NEAR(p.corner_force[2], 1.15, 1.15 * 5e-3);
  // Corner force geometry: |v - centroid| is L sqrt(2)/3 (hub) and L sqrt(5)/3 (tips).
  EXPECT_NEAR(p.corner_force[0], p.c * L * std::sqrt(2.0) / 3, 1e-12);
  EXPECT_NEAR(p.corner_force[1], p.c * L * std::sqrt(5.0) / 3, 1e-12);
  // Each tip is pulled inward by two quadrants: boom compression 4 c L / 3 (~2.07 N), a
  // quarter of the free-tip Euler load pi^2 E I / (4 L^2) (~7.7 N).
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(p.boom_axial_force[i], -4 * p.c * L / 3, 1e-9) << i;
  EXPECT_NEAR(p.boom_axial_force[0], -2.07, 0.01);
  EXPECT_NEAR(p.euler_load_free_tip, M_PI * M_PI * 124e9 * 2.83e-7 / (4 * L * L), 1e-9);
  EXPECT_NEAR(p.boom_axial_force[0] / -p.euler_load_free_tip, 0.27, 0.01);
  // About a quarter of the elements slightly compressive, below 10 % in all but 0.6 %.
  EXPECT_NEAR(p.compressive_fraction, 0.25, 0.05);
  EXPECT_LT(p.compressive_over_10pct, 0.006);
  // The membrane stress field is symmetric between quadrants (rotated by 90 degrees).
  const auto& mem = paperSail().structure.membranes();
  const Eigen::Matrix2d s0 = mem[0].sigma0, s1 = mem[900].sigma0;
  Eigen::Matrix2d R;
  R << 0, -1, 1, 0;
  EXPECT_LT((R * s0 * R.transpose() - s1).norm(), 1e-9 * s0.norm());
}

TEST(SailFem, MassAndInertiaExact) {
  const sail::SailFem& f = paperSail();
  const sail::RigidBodyProperties rb =
      sail::calcRigidBodyProperties(f.structure, f.structure.assembleMass());
  const double L = f.boom_length;
  // docs/theory.md section 4: 390.5376 kg; J11 = J22 = 196 253.5, J33 = 390 514.9 kg m^2 for
  // hub + membranes + booms as line masses + vane point masses.
  EXPECT_NEAR(rb.mass, 390.5376, 1e-6 * 390.5376);
  // The boom torsional inertia rho J_torsion L of the two booms along each in-plane axis is
  // the only cross-section term the Euler-Bernoulli consistent mass carries.
  const double torsion = 2 * 1908 * 5.66e-7 * L;
  EXPECT_NEAR(rb.inertia(0, 0) - torsion, 196253.5, 1e-6 * 196253.5);
  EXPECT_NEAR(rb.inertia(1, 1) - torsion, 196253.5, 1e-6 * 196253.5);
  EXPECT_NEAR(rb.inertia(2, 2), 390514.9, 1e-6 * 390514.9);
  // The same from closed-form integrals, tighter.
  const double rt = 1572 * 2.5e-6, mb = 1.08e-5 * 1908 * L;
  const double J11 =
      1014.35 + 4 * rt * std::pow(L, 4) / 12 + 2 * mb * L * L / 3 + 2 * 0.58 * L * L + torsion;
  const double J33 = 36.56 + 4 * rt * std::pow(L, 4) / 6 + 4 * mb * L * L / 3 + 4 * 0.58 * L * L;
  EXPECT_NEAR(rb.inertia(0, 0), J11, 1e-10 * J11);
  EXPECT_NEAR(rb.inertia(2, 2), J33, 1e-10 * J33);
  EXPECT_NEAR(rb.mass, 291.05 + 4 * rt * 5625 + 4 * mb + 4 * 0.58, 1e-10 * rb.mass);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (i != j) {
        EXPECT_NEAR(rb.inertia(i, j), 0.0, 1e-9 * J33);
      }
  EXPECT_LT(rb.p_cm_B.norm(), 1e-12);
}

TEST(SailFem, RigidModesHaveZeroEnergyWithPrestress) {
  const sail::SailFem& f = paperSail();
  const sail::SparseMatrixd K = f.structure.assembleStiffness();
  const sail::SparseMatrixd Kg = f.structure.assembleStiffness({false, true, false});
  const Eigen::MatrixXd R = f.structure.calcRigidModes(Eigen::Vector3d::Zero());
  double knorm = 0;
  for (int k = 0; k < K.outerSize(); ++k) knorm = std::max(knorm, K.col(k).cwiseAbs().sum());
  for (int k = 0; k < 6; ++k) {
    const double res = (K * R.col(k)).norm() / (knorm * R.col(k).norm());
    EXPECT_LT(res, 1e-14) << "rigid mode " << k;
  }
  // Membrane-only geometric energy of the rotation about x1 is positive and cancelled by the
  // booms' compression: check the two parts separately.
  sail::FeStructure mem_only = f.structure;
  for (auto& b : mem_only.updBeams()) b.axial_force = 0;
  const sail::SparseMatrixd Kgm = mem_only.assembleStiffness({false, true, false});
  const double e_mem = R.col(3).dot(Kgm * R.col(3)), e_all = R.col(3).dot(Kg * R.col(3));
  EXPECT_GT(e_mem, 1.0);
  EXPECT_LT(std::abs(e_all), 1e-10 * e_mem);
}

TEST(SailFem, TensionFieldRemovesCompression) {
  const sail::SailFem& f = paperSail();
  for (const auto& e : f.structure.membranes()) {
    const Eigen::Matrix2d tf = sail::calcTensionFieldStress(e.sigma0);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(tf);
    EXPECT_GE(es.eigenvalues().minCoeff(), -1e-9);
  }
}

}  // namespace
