// compareModalModels on meshes that are not nested (docs/fem_validation.md, "fem_compare"):
// - barycentric interpolation in B's triangles reproduces a linear field exactly (to round-off),
//   inside and, with clamped coordinates, at a point outside B's polygon;
// - two different meshes of the paper sail (12 and 18 divisions: only the nodes on the 1/6 grid
//   are in both) pair their first modes with MAC > 0.99;
// - principal angles: a rotated and scaled basis of the same 2-D subspace gives cosines 1 to
//   1e-12, orthogonal subspaces 0, and a known angle its cosine;
// - clusters of equal frequencies;
// - the eigen-solution does not depend on the shift: two shifts give the same frequencies to
//   1e-8 relative and the same (sub)spaces.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <cmath>
#include <random>

#include "sail/fem_export/fem_compare.h"
#include "sail/fem_export/fem_modal.h"
#include "sail/fem_export/sail_fem.h"

namespace {

sail::ModalModelData paperSail(int divisions, int modes, double shift = 0) {
  sail::SailDescription s;
  s.membrane.divisions = divisions;
  s.boom.elements = 12;
  s.corner_force_scale = 0.0145996;  // the 30-division value, held fixed (docs/fem_model.md)
  sail::ExportOptions o;
  o.modes = modes;
  o.shift = shift;
  return sail::exportSailModalModel(sail::buildSailFem(s), o).data;
}

// Replaces the mode shapes by the linear fields u_j(p) = A_j p + b_j (three columns).
void setLinearField(sail::ModalModelData& d) {
  const Eigen::Matrix3d A[3] = {
      (Eigen::Matrix3d() << 1, 2, 0.5, -1, 0.25, 3, 0.7, -0.3, 1).finished(),
      (Eigen::Matrix3d() << 0.1, -2, 1, 4, 0.5, -1, 2, 1, -0.5).finished(),
      (Eigen::Matrix3d() << -0.6, 0.9, 0, 0.2, -1.5, 2, 1, 1, 1).finished()};
  const Eigen::Vector3d b(0.5, -1.0, 2.0);
  d.Phi_nodes.resize(3 * d.nodes.rows(), 3);
  for (Eigen::Index i = 0; i < d.nodes.rows(); ++i)
    for (int j = 0; j < 3; ++j)
      d.Phi_nodes.block(3 * i, j, 3, 1) = A[j] * d.nodes.row(i).transpose() + (j + 1) * b;
}

TEST(FemCompare, BarycentricInterpolationReproducesALinearField) {
  sail::ModalModelData a = paperSail(12, 3), b = paperSail(18, 3);
  setLinearField(a);
  setLinearField(b);
  const sail::CommonPoints cp = sail::evaluateOnCommonPoints(a, b, 0);
  // Every node of the 12 mesh is common: the boom nodes and the membrane nodes on the 1/6 grid
  // match, the other membrane nodes are interpolated (inside B's polygon: distance 0).
  EXPECT_EQ(cp.node_a.size(), static_cast<size_t>(a.nodes.rows()));
  EXPECT_GT(cp.interpolated, cp.matched);
  EXPECT_LT(cp.max_interpolation_distance, 1e-9);
  const double scale = cp.phi_a.cwiseAbs().maxCoeff();
  EXPECT_LT((cp.phi_a - cp.phi_b).cwiseAbs().maxCoeff(), 1e-12 * scale);

  // A point 0.5 m outside quadrant 1's free edge (tip 1 to tip 2) at its midpoint: the nearest
  // triangle, clamped coordinates, so the value at the nearest point of the edge.
  const sail::TriangleLocator loc(b, 1);
  const double L = b.boom_length;
  const Eigen::Vector3d mid(L / 2, L / 2, 0),
      out = mid + 0.5 * Eigen::Vector3d(1, 1, 0).normalized();
  const sail::MeshLocation at = loc.locate(out);
  ASSERT_GE(at.triangle, 0);
  EXPECT_NEAR(at.distance, 0.5, 1e-9);
  EXPECT_GE(at.weights.minCoeff(), 0.0);
  EXPECT_NEAR(at.weights.sum(), 1.0, 1e-14);
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k)
    p += at.weights[k] * b.nodes.row(b.triangles(at.triangle, k)).transpose();
  EXPECT_LT((p - mid).norm(), 1e-9);
}

TEST(FemCompare, DifferentMeshesOfOneSailPairTheirFirstModes) {
  const sail::ModalModelData a = paperSail(12, 12), b = paperSail(18, 20);
  const sail::ModelComparison c = sail::compareModalModels(a, b);
  EXPECT_GT(c.interpolated_nodes, c.matched_nodes);
  for (int k = 0; k < 12; ++k)
    std::printf("mode %2d f %.6f -> %.6f (B %d) MAC %.5f subspace MAC %.5f\n", k + 1, c.f_a[k],
                c.f_b[c.cluster_partner[k]], c.cluster_partner[k] + 1, c.pair_mac[k],
                c.subspace_mac[k]);
  // Modes 1-3: single modes paired with themselves; 4/5: a degenerate pair, compared as a
  // subspace (its single-mode MACs depend on the solver's arbitrary rotation inside the pair).
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(c.pair[k], k);
    EXPECT_GT(c.pair_mac[k], 0.99) << "mode " << k + 1;
  }
  EXPECT_EQ(c.clusters_a[c.cluster_of_a[3]].size, 2);
  EXPECT_EQ(c.cluster_of_a[3], c.cluster_of_a[4]);
  // The shapes themselves change with the mesh (nested 12 vs 24 divisions: 0.957, 12 vs 36:
  // 0.910), so the pair's subspace MAC is a little lower than the single modes'.
  EXPECT_GT(c.subspace_mac[3], 0.98);
  EXPECT_EQ(c.cluster_partner[3], 3);
  EXPECT_EQ(c.cluster_partner[4], 4);
}

TEST(FemCompare, PrincipalAnglesOfSubspaces) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01;
  Eigen::MatrixXd a(50, 2);
  for (Eigen::Index i = 0; i < a.size(); ++i) a.data()[i] = n01(rng);
  Eigen::Matrix2d mix;
  mix << std::cos(0.7), -3 * std::sin(0.7), std::sin(0.7), 3 * std::cos(0.7);  // rotated, scaled
  const Eigen::VectorXd same = sail::principalCosines(a, a * mix);
  ASSERT_EQ(same.size(), 2);
  EXPECT_NEAR(same[0], 1.0, 1e-12);
  EXPECT_NEAR(same[1], 1.0, 1e-12);
  // The orthogonal complement's first two directions.
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(a);
  const Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(50, 4);
  const Eigen::VectorXd orth = sail::principalCosines(a, q.rightCols(2));
  EXPECT_NEAR(orth.maxCoeff(), 0.0, 1e-12);
  // A known angle: span{e1} and span{cos t e1 + sin t e2}.
  Eigen::MatrixXd e1 = Eigen::MatrixXd::Zero(5, 1), v = Eigen::MatrixXd::Zero(5, 1);
  e1(0) = 1;
  v(0) = std::cos(0.3);
  v(1) = std::sin(0.3);
  EXPECT_NEAR(sail::principalCosines(e1, 2 * v)[0], std::cos(0.3), 1e-14);
}

TEST(FemCompare, ClustersOfEqualFrequencies) {
  Eigen::VectorXd f(6);
  f << 1.0, 1.2, 1.2 * (1 + 1e-9), 1.3, 1.4, 1.4;
  const std::vector<sail::ModeCluster> c = sail::clusterModes(f, 1e-6);
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c[1].first, 1);
  EXPECT_EQ(c[1].size, 2);
  EXPECT_EQ(c[3].first, 4);
  EXPECT_EQ(c[3].size, 2);
  EXPECT_EQ(sail::clusterModes(f, 1e-12).size(), 5u);
}

TEST(FemCompare, EigenSolutionDoesNotDependOnTheShift) {
  // The automatic shift of the paper sail is -3.85e-4 rad^2/s^2 (docs/fem_model.md).
  // B has spare modes: the last mode of A may be one of a degenerate pair whose partner A did
  // not keep, and only B's whole pair contains it.
  const sail::ModalModelData a = paperSail(8, 16, -1e-4), b = paperSail(8, 20, -4e-3);
  const sail::ModelComparison c = sail::compareModalModels(a, b);
  for (int k = 0; k < 16; ++k) {
    EXPECT_NEAR(c.f_b[k] / c.f_a[k], 1.0, 1e-8) << "mode " << k + 1;
    EXPECT_EQ(c.cluster_partner[k], k) << "mode " << k + 1;
    EXPECT_GT(c.subspace_mac[k], 1 - 1e-8) << "mode " << k + 1;
  }
}

}  // namespace
