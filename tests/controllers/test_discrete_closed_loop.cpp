// The sampled closed loop (discrete_closed_loop.h) against closed forms: the ZOH of the
// rigid body and modes against the matrix exponential of the whole plant, a rigid body under a
// sampled PD law (known characteristic polynomial), a single mode under sampled rate feedback
// (known stability limit, found by the min-rate search), the limit of fast sampling (the
// continuous analysis), the margins against the loop-gain scaling they promise, and av2's
// estimator memory against TrajectoryVelocityEstimator stepped by hand.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "sail/controllers/discrete_closed_loop.h"

namespace {

const double kLb = 150.0 / std::sqrt(2.0);
const Eigen::Vector3d kJ(196253.5, 196253.5, 390514.9);
using sail::ControllerType;
const ControllerType kAll[] = {ControllerType::Attitude, ControllerType::Av1, ControllerType::Av2};

sail::ControlModel syntheticModel(int N, double zeta = 0.0, unsigned seed = 11) {
  sail::ControlModel m = sail::ControlModel::fromConventions(kLb, 390.5376, kJ.asDiagonal());
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  m.omega = Eigen::VectorXd::LinSpaced(N, 0.06, 3.0);
  m.zeta = Eigen::VectorXd::Constant(N, zeta);
  m.B_hat = Eigen::MatrixXd::NullaryExpr(N, 8, [&] { return 0.05 * g(rng); });
  for (int i = 0; i < N; i += 7) m.B_hat.row(i).setZero();  // modes the vanes cannot drive
  m.S_U = Eigen::MatrixXd::NullaryExpr(3, N, [&] { return 0.01 * g(rng); });
  m.S_Theta = Eigen::MatrixXd::NullaryExpr(3, N, [&] { return 1e-4 * g(rng); });
  m.validate();
  return m;
}

// The continuous plant x' = A x + B u in [x, x'] (no feedback), x = [U, Theta, eta].
void continuousPlant(const sail::ControlModel& m, Eigen::MatrixXd& A, Eigen::MatrixXd& B) {
  const int N = m.numModes(), n = 6 + N;
  A = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  A.topRightCorner(n, n).setIdentity();
  for (int i = 0; i < N; ++i) {
    A(n + 6 + i, 6 + i) = -m.omega[i] * m.omega[i];
    A(n + 6 + i, n + 6 + i) = -2 * m.zeta[i] * m.omega[i];
  }
  Eigen::MatrixXd Bl(n, 8);
  Bl << m.B_U / m.mass, m.inertia.inverse() * m.B_Theta, m.B_hat;
  B = Eigen::MatrixXd::Zero(2 * n, 8);
  B.bottomRows(n) = Bl;
}

TEST(DiscreteClosedLoop, PlantZohEqualsExponentialOfWholePlant) {
  const sail::ControlModel m = syntheticModel(9, 0.01);
  Eigen::MatrixXd A, B;
  continuousPlant(m, A, B);
  const double T = 0.7;
  const sail::ZohDiscretization z = sail::discretizeZoh(A, B, T);
  sail::DiscreteLoopOptions o;
  o.rateHz = 1.0 / T;
  const sail::DiscreteLoop L = sail::buildDiscreteLoop(ControllerType::Av1, m, {}, o);
  // Loop states: rows/cols 3..n-1 and n+3..2n-1 of [x, x'].
  const int n = 6 + m.numModes();
  std::vector<int> idx;
  for (int i = 3; i < n; ++i) idx.push_back(i);
  for (int i = n + 3; i < 2 * n; ++i) idx.push_back(i);
  ASSERT_EQ(L.F.rows(), static_cast<Eigen::Index>(idx.size()));
  for (std::size_t r = 0; r < idx.size(); ++r) {
    for (std::size_t c = 0; c < idx.size(); ++c)
      EXPECT_NEAR(L.F(r, c), z.Phi(idx[r], idx[c]), 1e-12) << r << "," << c;
    for (int c = 0; c < 8; ++c)
      EXPECT_NEAR(L.H(r, c), z.Gamma(idx[r], c), 1e-12 * z.Gamma.cwiseAbs().maxCoeff());
  }
}

TEST(DiscreteClosedLoop, RigidBodyUnderSampledPdHasClosedFormEigenvalues) {
  const sail::ControlModel m = syntheticModel(0);
  const sail::Gains g;
  const double kv = g.effectiveKv(kLb);
  for (double rate : {0.01, 0.05, 1.0, 10.0}) {
    const double T = 1.0 / rate;
    for (ControllerType t : {ControllerType::Attitude, ControllerType::Av1}) {
      sail::DiscreteLoopOptions o;
      o.rateHz = rate;
      const sail::DiscreteLoopAnalysis a = sail::analyzeDiscreteLoop(t, m, g, o, false);
      ASSERT_EQ(a.eigenvalues.size(), 6);
      // Per axis J theta'' = -k theta_k - c theta'_k held: z^2 - (2 - kT^2/2J - cT/J) z
      // + (1 - cT/J + kT^2/2J) = 0, c = k' or k_v (B_Th B_Th^T)_ii.
      const Eigen::Vector3d c = t == ControllerType::Attitude
                                    ? Eigen::Vector3d(Eigen::Vector3d::Constant(2500.0))
                                    : Eigen::Vector3d(Eigen::Vector3d(2, 2, 4) * kv * kLb * kLb);
      for (int i = 0; i < 3; ++i) {
        const double tr = 2 - 5.0 * T * T / (2 * kJ[i]) - c[i] * T / kJ[i];
        const double det = 1 - c[i] * T / kJ[i] + 5.0 * T * T / (2 * kJ[i]);
        const std::complex<double> d = std::sqrt(std::complex<double>(tr * tr - 4 * det));
        for (const std::complex<double> root : {(tr + d) / 2.0, (tr - d) / 2.0}) {
          double best = HUGE_VAL;
          for (Eigen::Index k = 0; k < a.eigenvalues.size(); ++k)
            best = std::min(best, std::abs(a.eigenvalues[k] - root));
          EXPECT_LT(best, 1e-7 * std::max(1.0, std::abs(root)))
              << sail::toString(t) << " rate " << rate << " axis " << i;
        }
      }
    }
  }
}

// x'' + w^2 x = u, u_k = -g x'_k held: stable iff g < w cot(w T / 2) (for w T < pi).
double singleModeMaxAbsZ(double w, double g, double T) {
  Eigen::MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, -w * w, 0;
  B << 0, 1;
  const sail::ZohDiscretization z = sail::discretizeZoh(A, B, T);
  Eigen::MatrixXd K(1, 2);
  K << 0, -g;
  const Eigen::MatrixXd Ad = z.Phi + z.Gamma * K;
  return Eigen::EigenSolver<Eigen::MatrixXd>(Ad, false).eigenvalues().cwiseAbs().maxCoeff();
}

TEST(DiscreteClosedLoop, SingleModeRateFeedbackHasKnownStabilityLimit) {
  const double w = 2.0, g = 0.8;
  const double Tstar = 2.0 / w * std::atan(w / g);  // g = w cot(w T* / 2)
  EXPECT_LT(singleModeMaxAbsZ(w, g, 0.99 * Tstar), 1.0);
  EXPECT_GT(singleModeMaxAbsZ(w, g, 1.01 * Tstar), 1.0);
  const sail::MinRateResult r = sail::findMinStableRate(
      [&](double rate) { return singleModeMaxAbsZ(w, g, 1.0 / rate) <= 1.0; });
  EXPECT_NEAR(r.minStableRateHz, 1.0 / Tstar, 2e-4 / Tstar);
  EXPECT_GT(r.highestUnstableRateHz, 0.0);
  EXPECT_LT(r.highestUnstableRateHz, r.minStableRateHz);
  EXPECT_FALSE(r.stableAtLow);
}

// s = R log z of the loop's eigenvalues against the continuous (Theta-hat, eta) eigenvalues.
double worstRelativeDeparture(ControllerType t, const sail::ControlModel& m, double rate) {
  sail::DiscreteLoopOptions o;
  o.rateHz = rate;
  const sail::DiscreteLoopAnalysis d = sail::analyzeDiscreteLoop(t, m, {}, o, false);
  const sail::ClosedLoopAnalysis c = sail::analyzeClosedLoop(t, m, {});
  EXPECT_EQ(d.eigenvalues.size(), c.eigenvaluesAttitudeElastic.size());
  double worst = 0;
  for (Eigen::Index k = 0; k < c.eigenvaluesAttitudeElastic.size(); ++k) {
    const std::complex<double> s = c.eigenvaluesAttitudeElastic[k];
    double best = HUGE_VAL;
    for (Eigen::Index j = 0; j < d.eigenvalues.size(); ++j)
      best = std::min(best, std::abs(rate * std::log(d.eigenvalues[j]) - s));
    worst = std::max(worst, best / std::abs(s));
  }
  return worst;
}

TEST(DiscreteClosedLoop, TendsToTheContinuousLoopAsTheRateGrows) {
  const sail::ControlModel m = syntheticModel(20, 0.005);
  for (ControllerType t : kAll) {
    const double at100 = worstRelativeDeparture(t, m, 100.0);
    EXPECT_LT(at100, 1e-3) << sail::toString(t);
    EXPECT_LT(worstRelativeDeparture(t, m, 1000.0), at100) << sail::toString(t);
  }
}

TEST(DiscreteClosedLoop, GainMarginIsWhereTheScaledLoopReachesTheUnitCircle) {
  const sail::ControlModel m = syntheticModel(0);
  sail::DiscreteLoopOptions o;
  o.rateHz = 0.02;  // slow enough for a finite gain margin of the rigid loops
  for (ControllerType t : {ControllerType::Attitude, ControllerType::Av1}) {
    const sail::DiscreteLoop L = sail::buildDiscreteLoop(t, m, {}, o);
    const sail::DiscreteLoopAnalysis a = sail::analyzeDiscreteLoop(t, m, {}, o, true);
    ASSERT_TRUE(a.stable);
    int checked = 0;
    for (const sail::LoopMargins& lm : a.margins) {
      if (!std::isfinite(lm.gainMarginDb)) continue;
      const double k = std::pow(10.0, lm.gainMarginDb / 20.0);
      auto maxAbsAt = [&](double scale) {
        Eigen::MatrixXd Ad = L.Ad + (scale - 1.0) * L.H.col(lm.channel) * L.Kz.row(lm.channel);
        return Eigen::EigenSolver<Eigen::MatrixXd>(Ad, false).eigenvalues().cwiseAbs().maxCoeff();
      };
      EXPECT_LT(maxAbsAt(0.98 * k), 1.0) << sail::toString(t) << " channel " << lm.channel;
      EXPECT_GT(maxAbsAt(1.02 * k), 1.0) << sail::toString(t) << " channel " << lm.channel;
      ++checked;
    }
    EXPECT_GT(checked, 0) << sail::toString(t);
  }
}

TEST(DiscreteClosedLoop, LoopResponseEqualsTheBrokenLoopSolvedDirectly) {
  const sail::ControlModel m = syntheticModel(6, 0.01);
  sail::DiscreteLoopOptions o;
  o.rateHz = 2.0;
  for (ControllerType t : kAll) {
    const sail::DiscreteLoop L = sail::buildDiscreteLoop(t, m, {}, o);
    const sail::DiscreteLoopAnalysis a = sail::analyzeDiscreteLoop(t, m, {}, o, true);
    ASSERT_GT(a.frequencyHz.size(), 400);
    for (int i : {0, 5}) {
      const Eigen::MatrixXd Fi = L.Ad - L.H.col(i) * L.Kz.row(i);  // loop i open
      for (Eigen::Index k = 0; k < a.frequencyHz.size(); k += 37) {
        const std::complex<double> z = std::polar(1.0, 2 * M_PI * a.frequencyHz[k] * L.period);
        const Eigen::MatrixXcd X =
            z * Eigen::MatrixXcd::Identity(Fi.rows(), Fi.cols()) - Fi.cast<std::complex<double>>();
        const Eigen::VectorXcd x = X.partialPivLu().solve(L.H.col(i).cast<std::complex<double>>());
        const std::complex<double> Lref = -(L.Kz.row(i).cast<std::complex<double>>() * x)(0);
        EXPECT_LT(std::abs(a.loopResponse(k, i) - Lref), 1e-7 * std::max(1.0, std::abs(Lref)))
            << sail::toString(t) << " loop " << i << " at " << a.frequencyHz[k] << " Hz";
      }
    }
  }
}

TEST(DiscreteClosedLoop, EstimatorMemoryMatchesTheEstimatorStepped) {
  const sail::ControlModel m = syntheticModel(4, 0.02);
  const sail::Gains g;
  const double kv = g.effectiveKv(kLb), T = 0.5;
  sail::DiscreteLoopOptions o;
  o.rateHz = 1.0 / T;
  o.estimator = true;
  o.estimatorOptions.cutoffFrequency = 0.01;
  const sail::DiscreteLoop L = sail::buildDiscreteLoop(ControllerType::Av2, m, g, o);
  // By hand: the full plant (ZOH of the whole), the law with the estimate, the estimator class.
  Eigen::MatrixXd A, B;
  continuousPlant(m, A, B);
  const sail::ZohDiscretization z = sail::discretizeZoh(A, B, T);
  const int N = m.numModes(), n = 6 + N;
  const sail::LinearFeedback f = sail::calcLinearFeedback(ControllerType::Av1, m, g);
  Eigen::MatrixXd Bl(n, 8);
  Bl << m.B_U, m.B_Theta, m.B_hat;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> nd;
  Eigen::VectorXd x = Eigen::VectorXd::NullaryExpr(2 * n, [&] { return 1e-3 * nd(rng); });
  sail::TrajectoryVelocityEstimator est(m.mass, o.estimatorOptions);
  const Eigen::Vector3d hub0 = x.segment<3>(n) + m.S_U * x.segment(n + 6, N);
  est.reset(hub0);
  // The loop's state: [Theta, eta, U', Theta', eta', U1_{-1} = hub0, U2_{-1} = 0, u_{-1} = 0].
  Eigen::VectorXd s(L.F.rows());
  s << x.segment(3, n - 3), x.segment(n, n), hub0, Eigen::VectorXd::Zero(11);
  Eigen::Matrix<double, 8, 1> uPrev = Eigen::Matrix<double, 8, 1>::Zero();
  for (int k = 0; k < 40; ++k) {
    const Eigen::Vector3d hub = x.segment<3>(n) + m.S_U * x.segment(n + 6, N);
    if (k > 0) est.update(T, m.B_U * uPrev, hub);
    const Eigen::Matrix<double, 8, 1> u = -f.Kp * x.head(n) - kv * Bl.transpose() * x.tail(n) +
                                          kv * m.B_U.transpose() * est.getEstimate_I();
    EXPECT_LT((L.Kz * s - u).norm(), 1e-9 * std::max(1e-6, u.norm())) << "step " << k;
    x = z.Phi * x + z.Gamma * u;
    s = L.Ad * s;
    uPrev = u;
  }
  EXPECT_LT((s.head(n - 3) - x.segment(3, n - 3)).norm(), 1e-9 * x.norm());
}

}  // namespace
