// Free-free modes and the exported modal model (docs/theory.md section 3, 5 and 9).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <set>

#include "sail/fem_export/fem_eigen.h"
#include "sail/fem_export/fem_modal.h"
#include "sail/geometry/constants.h"
#include "sail/modal_model/modal_model.h"
#include "scratch_dir.h"

namespace {

using sail::ExportOptions;
using sail::ModeSelection;

const sail::SailFem& paperSail() {
  static const sail::SailFem fem = sail::buildSailFem(sail::SailDescription{});
  return fem;
}

const sail::SailModalExport& paperExport() {
  static const sail::SailModalExport ex = [] {
    ExportOptions o;
    o.modes = 60;
    return sail::exportSailModalModel(paperSail(), o);
  }();
  return ex;
}

/// A coarse sail small enough for dense eigen-solves.
sail::SailFem smallSail() {
  sail::SailDescription s;
  s.membrane.divisions = 6;
  s.boom.elements = 6;
  return sail::buildSailFem(s);
}

Eigen::MatrixXd modes(const sail::SailModalExport& ex) {
  // Rebuild the full-DOF modes from the nodal shapes is not possible (rotations are not
  // exported), so tests that need phi use the library directly; this one uses Phi_nodes.
  return ex.data.Phi_nodes;
}

TEST(FreeFreeModes, SpectraAgreesWithDenseSolve) {
  const sail::SailFem f = smallSail();
  const sail::SparseMatrixd K = f.structure.assembleStiffness(), M = f.structure.assembleMass();
  const sail::FreeFreeModes ff = sail::calcFreeFreeModes(f.structure, K, M, 30, -1e-4);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es{Eigen::MatrixXd(K),
                                                               Eigen::MatrixXd(M)};
  const Eigen::VectorXd lam = es.eigenvalues();
  // The dense solver resolves the zero eigenvalues only to about eps * lambda_max.
  for (int k = 0; k < 6; ++k) EXPECT_LT(std::abs(lam[k]), 1e-6 * lam[6]);
  for (int k = 0; k < 30; ++k)
    EXPECT_NEAR(ff.lambda[k] / lam[6 + k], 1.0, 1e-6) << "mode " << k + 1;
}

TEST(FreeFreeModes, OrthonormalDiagonalAndFreeOfRigidMotion) {
  const sail::SailFem& f = paperSail();
  const sail::SailModalExport& ex = paperExport();
  const sail::FreeFreeModes ff = sail::calcFreeFreeModes(f.structure, ex.K, ex.M, 40, -1e-4);
  const Eigen::MatrixXd& P = ff.phi;
  const Eigen::MatrixXd G = P.transpose() * (ex.M * P);
  const Eigen::MatrixXd Kd = P.transpose() * (ex.K * P);
  EXPECT_LT((G - Eigen::MatrixXd::Identity(40, 40)).cwiseAbs().maxCoeff(), 1e-10);
  const double lmax = ff.lambda.maxCoeff();
  EXPECT_LT((Kd - Eigen::MatrixXd(ff.lambda.asDiagonal())).cwiseAbs().maxCoeff(), 1e-9 * lmax);
  // M-orthogonal to the exact rigid modes about the CM (mean-axis conditions).
  const Eigen::MatrixXd C = ff.rigid.rigid_modes.transpose() * (ex.M * P);
  EXPECT_LT(C.cwiseAbs().maxCoeff(), 1e-10);
  for (int k = 1; k < 40; ++k) EXPECT_GE(ff.lambda[k], ff.lambda[k - 1]);
  EXPECT_EQ(ff.near_zero.size(), 6);
  EXPECT_LT(ff.near_zero.cwiseAbs().maxCoeff(), 1e-8 * ff.lambda[0]);
  // Independent residual: each mode satisfies K phi = lambda M phi.
  for (int k = 0; k < 40; k += 13) {
    const Eigen::VectorXd r = ex.K * P.col(k) - ff.lambda[k] * (ex.M * P.col(k));
    EXPECT_LT(r.norm(), 1e-6 * ff.lambda[k] * (ex.M * P.col(k)).norm()) << k;
  }
}

TEST(ModalExport, RigidBodyAndIdentities) {
  const sail::ModalModelData& d = paperExport().data;
  const double L = d.boom_length;
  EXPECT_NEAR(d.mass, 390.5376, 1e-6 * 390.5376);
  // B_Theta lateral columns: docs/theory.md section 3.
  Eigen::Matrix<double, 3, 8> expect;
  expect << 0, 0, 0, 1, 0, 0, 0, -1,  //
      0, -1, 0, 0, 0, 1, 0, 0,        //
      1, 0, 1, 0, 1, 0, 1, 0;
  expect *= L;
  Eigen::Matrix<double, 3, 8> bt, bu;
  for (int k = 0; k < 8; ++k) {
    bt.col(k) = d.B_Theta.col(d.lateral_columns[k]);
    bu.col(k) = d.B_U.col(d.lateral_columns[k]);
  }
  EXPECT_LT((bt - expect).cwiseAbs().maxCoeff(), 1e-12 * L);
  // R of Eq. 19 in closed form: rows [0 0 0 1 0 0 0 -1]/(2L), [0 -1 0 0 0 1 0 0]/(2L),
  // [1 0 1 0 1 0 1 0]/(4L).
  Eigen::Matrix<double, 3, 8> R19;
  R19 << 0, 0, 0, 1, 0, 0, 0, -1,  //
      0, -1, 0, 0, 0, 1, 0, 0,     //
      0.5, 0, 0.5, 0, 0.5, 0, 0.5, 0;
  R19 /= 2 * L;
  EXPECT_LT((d.R - R19).cwiseAbs().maxCoeff(), 1e-15);
  // F = R^T allocates any torque exactly (B_Theta_l R^T = I, Eq. 21) and R B_U^T = 0.
  EXPECT_LT((bt * d.R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_LT((d.R * bu.transpose()).cwiseAbs().maxCoeff(), 1e-15);
  // Axial vane forces pass through the CM: no torque.
  for (int i = 0; i < 4; ++i) EXPECT_LT(d.B_Theta.col(3 * i).norm(), 1e-12);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(d.p_tip_B.row(i).norm(), L, 1e-12);
}

TEST(ModalExport, OutputRowsConsistentWithNodalShapes) {
  const sail::SailModalExport& ex = paperExport();
  const sail::ModalModelData& d = ex.data;
  const sail::SailFem& f = paperSail();
  const int N = static_cast<int>(d.omega.size());
  ASSERT_EQ(N, 60);
  const Eigen::MatrixXd Phi = modes(ex);
  // B_hat of vane 1 = K1 components of the tip-1 translation rows (K1 = B for boom 1).
  EXPECT_LT((d.B_hat.leftCols(3).transpose() - d.S_b1_tip).cwiseAbs().maxCoeff(), 1e-14);
  // Vane 2: K2 x = +x2, y = -x1, z = x3.
  const int t2 = f.tip_node[1];
  for (int k = 0; k < N; ++k) {
    EXPECT_NEAR(d.B_hat(k, 3), Phi(3 * t2 + 1, k), 1e-14);
    EXPECT_NEAR(d.B_hat(k, 4), -Phi(3 * t2 + 0, k), 1e-14);
    EXPECT_NEAR(d.B_hat(k, 5), Phi(3 * t2 + 2, k), 1e-14);
  }
  for (int c = 0; c < 3; ++c) {
    EXPECT_LT((d.S_U.row(c) - Phi.row(3 * f.hub_node + c)).norm(), 1e-15);
    EXPECT_LT((d.S_s1.row(c) - Phi.row(3 * f.probe_s1[0].first + c)).norm(), 1e-15);
  }
  // Q_hat from the mesh: unit normal traction puts A/3 on each triangle node.
  Eigen::VectorXd q = Eigen::VectorXd::Zero(N);
  double area = 0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (int t = 0; t < d.triangles.rows(); ++t) {
    const Eigen::Vector3d a = d.nodes.row(d.triangles(t, 0)), b = d.nodes.row(d.triangles(t, 1)),
                          c = d.nodes.row(d.triangles(t, 2));
    const double At = 0.5 * (b - a).cross(c - a).norm();
    area += At;
    moment += At * (a + b + c) / 3;
    for (int v = 0; v < 3; ++v) q += At / 3 * Phi.row(3 * d.triangles(t, v) + 2).transpose();
  }
  EXPECT_LT((q - d.Q_hat.col(2)).cwiseAbs().maxCoeff(),
            1e-10 * d.Q_hat.col(2).cwiseAbs().maxCoeff());
  EXPECT_NEAR(d.area, 22500.0, 1e-8);
  EXPECT_NEAR(area, d.area, 1e-8);
  EXPECT_LT((moment - d.area_first_moment).norm(), 1e-8);
  EXPECT_LT(d.area_first_moment.norm(), 1e-8);
  // Mode characters come from the classifier's names.
  const std::set<std::string> names(sail::modeCharacterNames().begin(),
                                    sail::modeCharacterNames().end());
  for (const std::string& c : d.mode_character) EXPECT_TRUE(names.count(c)) << c;
  EXPECT_EQ(d.mode_character[0], "boom out-of-plane");
  EXPECT_EQ(d.mode_character[1], "membrane");
}

TEST(ModalExport, FileRoundTrip) {
  const sail::ModalModel m = sail::ModalModel::fromData(paperExport().data, "test");
  const std::string path = sail::test::scratchFile("roundtrip.h5");
  sail::writeModalModel(m, path);
  const sail::ModalModel r = sail::readModalModel(path);
  EXPECT_EQ(r.numModes(), m.numModes());
  EXPECT_EQ(r.numNodes(), m.numNodes());
  EXPECT_LT((r->omega - m->omega).norm(), 1e-15);
  EXPECT_LT((r->B_hat - m->B_hat).norm(), 1e-15);
  EXPECT_LT((r->Phi_nodes - m->Phi_nodes).norm(), 1e-15);
  EXPECT_EQ(r->mode_character, m->mode_character);
  std::remove(path.c_str());
}

TEST(ModalExport, ParticipationSelectionReachesVaneDrivenModes) {
  const sail::SailFem f = smallSail();
  ExportOptions o;
  o.modes = 8;
  o.selection = ModeSelection::Participation;
  o.pool = 60;
  const sail::SailModalExport sel = sail::exportSailModalModel(f, o);
  ExportOptions all;
  all.modes = 60;
  const sail::SailModalExport ref = sail::exportSailModalModel(f, all);
  // The mode with the largest vane static participation in the pool is kept, and the kept
  // set reaches above the 8 lowest modes.
  int best = 0;
  double best_score = 0;
  for (int k = 0; k < 60; ++k) {
    const double sc = ref.data.B_hat.row(k).norm() / std::pow(ref.data.omega[k], 2);
    if (sc > best_score) {
      best_score = sc;
      best = k;
    }
  }
  bool found = false;
  for (int k = 0; k < 8; ++k)
    found |= std::abs(sel.data.omega[k] / ref.data.omega[best] - 1) < 1e-9;
  EXPECT_TRUE(found);
  EXPECT_GT(sel.data.omega[7], ref.data.omega[7] * (1 + 1e-9));
  for (int k = 1; k < 8; ++k) EXPECT_GT(sel.data.omega[k], sel.data.omega[k - 1]);
}

TEST(ModalExport, FmaxSelectionKeepsExactlyTheModesBelow) {
  const sail::SailFem f = smallSail();
  ExportOptions all;
  all.modes = 80;
  const sail::SailModalExport ref = sail::exportSailModalModel(f, all);
  const double fmax = 0.5 * (ref.data.omega[30] + ref.data.omega[31]) / (2 * sail::kPi);
  ExportOptions o;
  o.selection = ModeSelection::Fmax;
  o.fmax = fmax;
  const sail::SailModalExport sel = sail::exportSailModalModel(f, o);
  ASSERT_EQ(sel.data.omega.size(), 31);
  EXPECT_LT((sel.data.omega - ref.data.omega.head(31)).cwiseAbs().maxCoeff(),
            1e-9 * ref.data.omega[30]);
}

TEST(ModalExport, StaticCorrectionRecoversStaticDeflection) {
  // Inertia-relief static response of the tip to lateral vane forces: from all modes of a
  // dense solve versus 10 modes with and without static-correction vectors.
  const sail::SailFem f = smallSail();
  const sail::SparseMatrixd K = f.structure.assembleStiffness(), M = f.structure.assembleMass();
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es{Eigen::MatrixXd(K),
                                                               Eigen::MatrixXd(M)};
  const Eigen::MatrixXd Pall = es.eigenvectors().rightCols(K.rows() - 6);
  const Eigen::VectorXd lall = es.eigenvalues().tail(K.rows() - 6);
  const int tip = f.tip_node[0];
  // Exact: tip-1 translation per unit f3 on vane 1 (column 2) and f2 on vane 2 (column 4).
  auto exact = [&](int node, int load_node, int load_dir) {
    Eigen::Vector3d u = Eigen::Vector3d::Zero();
    for (int k = 0; k < lall.size(); ++k)
      for (int c = 0; c < 3; ++c)
        u[c] += Pall(f.structure.dof(node, c), k) * Pall(f.structure.dof(load_node, load_dir), k) /
                lall[k];
    return u;
  };
  auto reduced = [&](const sail::ModalModelData& d, int col) {
    Eigen::Vector3d u = Eigen::Vector3d::Zero();
    for (int k = 0; k < d.omega.size(); ++k)
      u += d.S_b1_tip.col(k) * d.B_hat(k, col) / std::pow(d.omega[k], 2);
    return u;
  };
  ExportOptions o;
  o.modes = 10;
  const sail::SailModalExport plain = sail::exportSailModalModel(f, o);
  o.static_correction = true;
  const sail::SailModalExport corr = sail::exportSailModalModel(f, o);
  EXPECT_GT(corr.data.omega.size(), 10);
  int n_corr = 0;
  for (const auto& c : corr.data.mode_character) n_corr += c == "static correction";
  EXPECT_EQ(n_corr, corr.data.omega.size() - 10);
  for (int k = 1; k < corr.data.omega.size(); ++k)
    EXPECT_GE(corr.data.omega[k], corr.data.omega[k - 1]);
  // Vane 1 f3 (B z at tip 1) and vane 2 f2 (-B x at tip 2).
  const Eigen::Vector3d ex1 = exact(tip, tip, 2);
  const Eigen::Vector3d ex2 = -exact(tip, f.tip_node[1], 0);
  EXPECT_LT((reduced(corr.data, 2) - ex1).norm(), 1e-6 * ex1.norm());
  EXPECT_LT((reduced(corr.data, 4) - ex2).norm(), 1e-6 * ex2.norm());
  EXPECT_GT((reduced(plain.data, 2) - ex1).norm(), 1e-3 * ex1.norm());
}

TEST(ModalExport, TensionFieldStillSixRigidModes) {
  const sail::SailFem f = smallSail();
  ExportOptions o;
  o.modes = 10;
  o.tension_field = true;
  const sail::SailModalExport ex = sail::exportSailModalModel(f, o);
  EXPECT_EQ(ex.report.near_zero.size(), 6);
  EXPECT_LT(ex.report.near_zero.cwiseAbs().maxCoeff(), 1e-2 * std::pow(ex.data.omega[0], 2));
}

TEST(ModalExport, BadOptionsThrow) {
  const sail::SailFem f = smallSail();
  ExportOptions o;
  o.modes = 0;
  EXPECT_THROW(sail::exportSailModalModel(f, o), std::invalid_argument);
  o.modes = 10;
  o.selection = ModeSelection::Fmax;
  o.fmax = -1;
  EXPECT_THROW(sail::exportSailModalModel(f, o), std::invalid_argument);
}

}  // namespace
