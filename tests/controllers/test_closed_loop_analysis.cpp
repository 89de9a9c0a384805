// Linear closed-loop analysis (Eq. 22, 26, 28, 32) on synthetic models built from the
// K-frame conventions plus random modal rows: passivity of attitude and av2, the exact Eq. 28
// split for all three, analytic rigid-body roots, and agreement with the implemented laws.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "sail/controllers/closed_loop_analysis.h"

namespace {

const double kLb = 150.0 / std::sqrt(2.0);
using sail::ControllerType;
const ControllerType kAll[] = {ControllerType::Attitude, ControllerType::Av1, ControllerType::Av2};

sail::ControlModel syntheticModel(int N, unsigned seed = 11) {
  sail::ControlModel m = sail::ControlModel::fromConventions(
      kLb, 390.5376, Eigen::Vector3d(196253.5, 196253.5, 390514.9).asDiagonal());
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  m.omega = Eigen::VectorXd::LinSpaced(N, 0.06, 3.0);
  m.zeta = Eigen::VectorXd::Zero(N);
  m.B_hat = Eigen::MatrixXd::NullaryExpr(N, 8, [&] { return 0.05 * g(rng); });
  // A few modes the vanes cannot drive (in-plane membrane modes): they stay undamped.
  for (int i = 0; i < N; i += 7) m.B_hat.row(i).setZero();
  m.S_U = Eigen::MatrixXd::NullaryExpr(3, N, [&] { return 0.01 * g(rng); });
  m.S_Theta = Eigen::MatrixXd::NullaryExpr(3, N, [&] { return 1e-4 * g(rng); });
  m.validate();
  return m;
}

double roundOff(const sail::ClosedLoopAnalysis& a) {
  return 1e-9 * std::max(1.0, a.eigenvalues.cwiseAbs().maxCoeff());
}

TEST(ClosedLoopAnalysis, FeedbackMatchesImplementedLaws) {
  const sail::ControlModel m = syntheticModel(12);
  for (ControllerType t : kAll) {
    const sail::LinearFeedback a = sail::calcLinearFeedback(t, m, {});
    const sail::LinearFeedback p = sail::probeLinearFeedback(t, m, {});
    EXPECT_LE((a.Kp - p.Kp).cwiseAbs().maxCoeff(), 1e-7 * a.Kp.cwiseAbs().maxCoeff())
        << sail::toString(t);
    EXPECT_LE((a.Kd - p.Kd).cwiseAbs().maxCoeff(), 1e-12 * a.Kd.cwiseAbs().maxCoeff())
        << sail::toString(t);
  }
}

TEST(ClosedLoopAnalysis, RigidRootsAreAnalytic) {
  const sail::ControlModel m = syntheticModel(0);
  const sail::Gains g;
  const double kv = g.effectiveKv(kLb);
  const Eigen::Vector3d J(196253.5, 196253.5, 390514.9);
  for (ControllerType t : kAll) {
    const sail::ClosedLoopAnalysis a = sail::analyzeClosedLoop(t, m, g);
    ASSERT_EQ(a.eigenvalues.size(), 12);
    // Per axis: J s^2 + c s + k = 0 with c = k' (attitude) or k_v (B_Th B_Th^T)_ii = k_v L^2 (2, 2,
    // 4).
    const Eigen::Vector3d c =
        t == ControllerType::Attitude
            ? Eigen::Vector3d::Constant(2500.0)
            : Eigen::Vector3d(kv * 2 * kLb * kLb, kv * 2 * kLb * kLb, kv * 4 * kLb * kLb);
    for (int i = 0; i < 3; ++i) {
      for (int sgn = -1; sgn <= 1; sgn += 2) {
        const std::complex<double> disc =
            std::sqrt(std::complex<double>(c[i] * c[i] - 4 * J[i] * 5.0));
        const std::complex<double> root = (-c[i] + double(sgn) * disc) / (2 * J[i]);
        double best = HUGE_VAL;
        for (Eigen::Index k = 0; k < a.eigenvalues.size(); ++k)
          best = std::min(best, std::abs(a.eigenvalues[k] - root));
        EXPECT_LT(best, 1e-9 * std::abs(root)) << sail::toString(t) << " axis " << i;
      }
    }
    EXPECT_EQ(a.maxRealTrajectory, 0.0);  // free translation: s = 0 (six times)
  }
}

void checkPassivity(int N) {
  const sail::ControlModel m = syntheticModel(N);
  for (ControllerType t : kAll) {
    SCOPED_TRACE(sail::toString(t) + " N = " + std::to_string(N));
    const sail::ClosedLoopAnalysis a = sail::analyzeClosedLoop(t, m);
    const double tol = roundOff(a);
    ASSERT_EQ(a.eigenvalues.size(), 2 * (6 + N));
    ASSERT_EQ(a.eigenvaluesAttitudeElastic.size() + a.eigenvaluesTrajectory.size(),
              a.eigenvalues.size());
    // No law feeds the trajectory back (R B_U^T = 0 and E cancels the B_U rows), so the
    // spectrum is the union of the two subsystems'.
    EXPECT_LE(a.trajectoryFeedbackNorm, 1e-12);
    EXPECT_NEAR(a.maxRealAll, std::max(a.maxRealAttitudeElastic, a.maxRealTrajectory), tol);
    EXPECT_GE(a.stiffnessSymMinEig, -1e-9);
    // Eq. 28 split: reassembles exactly, P PSD, N NSD, S skew, in both coordinate sets.
    for (const sail::DampingSplit* sp : {&a.splitModal, &a.splitHub}) {
      EXPECT_LT(sp->reassemblyError, 1e-13);
      EXPECT_GE(sp->P_minEig, -1e-12 * a.dampingSymMaxEig);
      EXPECT_LE(sp->N_maxEig, 1e-12 * a.dampingSymMaxEig);
      EXPECT_LT(sp->S_symmetryError, 1e-15);
    }
    if (t != ControllerType::Av1) {
      // Eq. 22 and 32: symmetric PSD damping and stiffness on attitude and elastic modes.
      EXPECT_LE(a.maxRealAttitudeElastic, tol);
      EXPECT_LE(a.maxRealAll, tol);
      EXPECT_GE(a.dampingSymMinEig, -1e-12 * a.dampingSymMaxEig);
      EXPECT_LE(a.dampingSkewNorm, 1e-12 * a.dampingSymMaxEig);
    } else {
      // Eq. 26-28: not symmetric; in hub coordinates the (Theta, u) block is the PSD
      // k_v B~ B~^T of the first term and the trajectory term is -k_v/4 B_U B_U^T.
      EXPECT_GT(a.dampingSkewNorm, 1e-9 * a.dampingSymMaxEig);
      EXPECT_GE(a.hubDampingSymMinEig, -1e-12 * a.dampingSymMaxEig);
      const Eigen::MatrixXd NUU = -0.25 * a.kV * m.B_U * m.B_U.transpose();
      EXPECT_LT((a.splitHub.N.topLeftCorner(3, 3) - NUU).cwiseAbs().maxCoeff(), 1e-15);
      EXPECT_LT(a.splitHub.N.bottomRightCorner(3 + N, 3 + N).cwiseAbs().maxCoeff(), 1e-18);
    }
    if (t == ControllerType::Attitude) {
      EXPECT_GE(a.dampingSymMinEigAll, -1e-12 * a.dampingSymMaxEig);
    }
  }
}

TEST(ClosedLoopAnalysis, PassivityAndSplitN20) { checkPassivity(20); }
TEST(ClosedLoopAnalysis, PassivityAndSplitN100) { checkPassivity(100); }

TEST(ClosedLoopAnalysis, HubCoordinatesHaveTheSameSpectrum) {
  const sail::ControlModel m = syntheticModel(15);
  for (ControllerType t : kAll) {
    const sail::ClosedLoopAnalysis a = sail::analyzeClosedLoop(t, m);
    Eigen::VectorXcd eh = sail::calcQuadraticEigenvalues(a.hub.M, a.hub.D, a.hub.K);
    auto sorted = [](Eigen::VectorXcd v) {
      std::vector<std::complex<double>> s(v.data(), v.data() + v.size());
      std::sort(s.begin(), s.end(), [](auto x, auto y) {
        return std::abs(x.imag() - y.imag()) > 1e-9 ? x.imag() < y.imag() : x.real() < y.real();
      });
      return s;
    };
    const auto s1 = sorted(a.eigenvalues), s2 = sorted(eh);
    for (std::size_t i = 0; i < s1.size(); ++i)
      EXPECT_LT(std::abs(s1[i] - s2[i]), 1e-8) << sail::toString(t);
  }
}

TEST(ClosedLoopAnalysis, RejectsBadInput) {
  sail::ControlModel m = syntheticModel(3);
  sail::Gains g;
  g.kPrime = 0;
  EXPECT_THROW(sail::analyzeClosedLoop(ControllerType::Attitude, m, g), std::invalid_argument);
  m.S_U.resize(3, 2);
  EXPECT_THROW(sail::analyzeClosedLoop(ControllerType::Av1, m), std::invalid_argument);
}

}  // namespace
