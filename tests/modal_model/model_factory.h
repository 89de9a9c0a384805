#pragma once
/// \file model_factory.h
/// A small, consistent modal model for the modal_model tests: the rigid-body figures of
/// docs/theory.md section 4, tips on the four booms of docs/theory.md section 3, B_U and B_Theta
/// built from the tip positions and the K-frames (independently of the library), R from Eq. 19, and
/// a 9-node mesh (hub, four tips, four boom midpoints; four quadrant triangles; eight boom
/// segments). Modal quantities are deterministic pseudo-random numbers with full mantissas, so
/// that a round trip that loses bits or swaps indices is caught.

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "sail/geometry/constants.h"
#include "sail/modal_model/modal_model.h"

namespace sail::test {

inline const double kBoomLength = 150.0 / std::sqrt(2.0);  ///< [m] L_b of docs/theory.md section 4

/// Outward direction d_i of boom i = 1..4 in B: +x1, +x2, -x1, -x2 (docs/theory.md section 3).
inline Eigen::Vector3d boomDirection_B(int i) {
  static const Eigen::Vector3d d[4] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                       -Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitY()};
  return d[i - 1];
}

/// R_BK of boom-tip frame K_i: columns are K_i x = d_i, K_i y = z x x, K_i z = B z, in B.
inline Eigen::Matrix3d calcR_BK(int i) {
  Eigen::Matrix3d R;
  R.col(0) = boomDirection_B(i);
  R.col(2) = Eigen::Vector3d::UnitZ();
  R.col(1) = R.col(2).cross(R.col(0));
  return R;
}

/// Fills a matrix with deterministic values in [-scale, scale].
template <class M>
void fillPseudoRandom(M& m, std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  for (Eigen::Index c = 0; c < m.cols(); ++c)
    for (Eigen::Index r = 0; r < m.rows(); ++r) m(r, c) = u(rng);
}

/// A consistent model with \p N modes (see the file comment).
inline ModalModelData makeModelData(int N = 5, unsigned seed = 2026) {
  std::mt19937_64 rng(seed);
  const double L = kBoomLength;
  ModalModelData d;

  d.mass = 390.5376;
  d.inertia << 196253.5, 12.5, -3.25,  //
      12.5, 196253.5, 0.75,            //
      -3.25, 0.75, 390514.9;

  d.omega.resize(N);
  d.zeta.resize(N);
  for (int k = 0; k < N; ++k) {
    d.omega[k] = 2 * sail::kPi * (0.0101 + 0.0037 * k);  // ascending, 0.01 Hz and up
    d.zeta[k] = 1e-3 * (k % 3);                          // includes zeros
    d.mode_character.push_back(k % 2 ? "membrane quadrant " + std::to_string(k % 4 + 1)
                                     : "boom out-of-plane");
  }

  for (int i = 1; i <= kNumVanes; ++i) {
    const Eigen::Vector3d p_tip_B = L * boomDirection_B(i);
    d.p_tip_B.row(i - 1) = p_tip_B.transpose();
    const Eigen::Matrix3d R_BK = calcR_BK(i);
    for (int k = 0; k < 3; ++k) {
      d.B_U.col(3 * (i - 1) + k) = R_BK.col(k);
      d.B_Theta.col(3 * (i - 1) + k) = p_tip_B.cross(R_BK.col(k));
    }
  }
  Matrix3x8 B_Theta_l;
  for (int j = 0; j < kNumLateral; ++j) B_Theta_l.col(j) = d.B_Theta.col(d.lateral_columns[j]);
  d.R = calcR(B_Theta_l);

  d.B_hat.resize(N, kNumVaneForces);
  fillPseudoRandom(d.B_hat, rng, 0.05);
  d.Q_hat.resize(N, 3);
  fillPseudoRandom(d.Q_hat, rng, 40.0);
  d.area = 150.0 * 150.0;
  d.area_first_moment << 0.5, -0.25, 0.125;

  for (Eigen::MatrixXd* S : {&d.S_U, &d.S_Theta, &d.S_b1_tip, &d.S_s1}) {
    S->resize(3, N);
    fillPseudoRandom(*S, rng, 0.02);
  }

  d.p_s1_B << L / 2, L / 2, 0;
  d.boom_length = L;
  d.vane_area = kPaperVaneArea;

  d.nodes.resize(9, 3);
  d.nodes.row(0).setZero();
  for (int i = 1; i <= 4; ++i) {
    d.nodes.row(i) = L * boomDirection_B(i).transpose();
    d.nodes.row(4 + i) = 0.5 * L * boomDirection_B(i).transpose();
  }
  d.Phi_nodes.resize(3 * d.nodes.rows(), N);
  fillPseudoRandom(d.Phi_nodes, rng, 0.07);
  d.triangles.resize(4, 3);
  d.triangle_quadrant.resize(4);
  d.boom_segments.resize(8, 2);
  for (int j = 1; j <= 4; ++j) {
    d.triangles.row(j - 1) << 0, j, j % 4 + 1;  // (hub, tip j, tip j+1)
    d.triangle_quadrant[j - 1] = j;
    d.boom_segments.row(2 * (j - 1)) << 0, 4 + j;
    d.boom_segments.row(2 * (j - 1) + 1) << 4 + j, j;
  }

  d.sail_parameters =
      "# test sail\nside: 150.0   # [m]\nmembrane:\n  thickness: 2.5e-6  # [m] 2.5 \xC2\xB5m\n";
  d.provenance.software = "sailsim modal_model tests";
  d.provenance.created_utc = "2026-12-13T09:00:00Z";
  d.provenance.source_file = "sail.yaml";
  d.provenance.options = "modes=" + std::to_string(N) + " selection=count";
  return d;
}

/// A mesh-convergence verdict for a model with \p N modes (N >= 2): three straight-family levels,
/// pseudo-random values with full mantissas, mode 1 converged, the last mode without a partner
/// on the finest mesh (NaN values, not converged).
inline ModeConvergence makeConvergence(int N, unsigned seed = 2027) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ModeConvergence c;
  c.family = "straight";
  c.mesh_parameter = Eigen::Vector3d(30, 60, 90);
  c.criterion = "test criterion: change < 1 % and a plausible order";
  c.converged = Eigen::VectorXi::Zero(N);
  c.relative_change.resize(N);
  c.extrapolated_error.resize(N);
  c.observed_order.resize(N);
  c.subspace_mac.resize(N);
  c.frequency.resize(N, 3);
  for (int k = 0; k < N; ++k) {
    c.converged[k] = k % 2 == 0 && k + 1 < N ? 1 : 0;
    c.relative_change[k] = -0.05 * u(rng);
    c.extrapolated_error[k] = 0.1 * u(rng);
    c.observed_order[k] = 0.25 + 3.75 * u(rng);
    c.subspace_mac[k] = u(rng);
    for (int l = 0; l < 3; ++l) c.frequency(k, l) = 0.01 + 0.01 * u(rng);
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  c.relative_change[N - 1] = c.extrapolated_error[N - 1] = c.observed_order[N - 1] = nan;
  c.subspace_mac[N - 1] = c.frequency(N - 1, 2) = nan;
  return c;
}

}  // namespace sail::test
