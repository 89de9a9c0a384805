// Sensors, laws, quaternions and the estimator of sail::control against hand-computed values
// and the identities of docs/theory.md section 3.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "sail/controllers/control.h"

namespace {

using sail::kPi;
const double kLb = 150.0 / std::sqrt(2.0);

sail::ControlModel paperRigid() {
  return sail::ControlModel::fromConventions(
      kLb, 390.5376, Eigen::Vector3d(196253.5, 196253.5, 390514.9).asDiagonal());
}

Eigen::Vector4d axisAngle(const Eigen::Vector3d& axis, double angle) {
  Eigen::Vector4d q;
  q << std::cos(angle / 2), std::sin(angle / 2) * axis.normalized();
  return q;
}

Eigen::Matrix3d elementary(int axis, double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
}

// --- conventions (docs/theory.md section 3) ----------------------------------------------------

TEST(ControlConventions, RAndFIdentities) {
  const sail::ControlModel m = paperRigid();
  sail::Matrix3x8 BTheta;
  BTheta << 0, 0, 0, 1, 0, 0, 0, -1, 0, -1, 0, 0, 0, 1, 0, 0, 1, 0, 1, 0, 1, 0, 1, 0;
  BTheta *= kLb;
  EXPECT_NEAR((m.B_Theta - BTheta).cwiseAbs().maxCoeff(), 0.0, 1e-12);
  sail::Matrix3x8 R19;  // Eq. 19
  R19 << 0, 0, 0, 2, 0, 0, 0, -2, 0, -2, 0, 0, 0, 2, 0, 0, 1, 0, 1, 0, 1, 0, 1, 0;
  R19 /= 4 * kLb;
  EXPECT_NEAR((m.R - R19).cwiseAbs().maxCoeff(), 0.0, 1e-17);
  // F = R^T turns a torque into forces that make exactly that torque (Eq. 21).
  EXPECT_NEAR((m.B_Theta * m.R.transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-14);
  EXPECT_NEAR((m.R * m.B_U.transpose()).norm(), 0.0, 1e-16);        // R B_U^T = 0
  EXPECT_NEAR((m.B_U * m.B_Theta.transpose()).norm(), 0.0, 1e-12);  // B_U B_Theta^T = 0
}

// --- quaternions ----------------------------------------------------------------------------

TEST(ControlQuaternion, HamiltonProduct) {
  const Eigen::Vector4d i(0, 1, 0, 0), j(0, 0, 1, 0), k(0, 0, 0, 1);
  EXPECT_NEAR((sail::multiplyQuaternions(i, j) - k).norm(), 0.0, 1e-15);  // ij = k
  EXPECT_NEAR((sail::multiplyQuaternions(j, i) + k).norm(), 0.0, 1e-15);  // ji = -k
  EXPECT_NEAR((sail::multiplyQuaternions(i, i) + Eigen::Vector4d(1, 0, 0, 0)).norm(), 0.0, 1e-15);
  // R(a b) = R(a) R(b): quaternions compose like the rotations they map.
  const Eigen::Vector4d a = axisAngle({1, 2, 3}, 0.7), b = axisAngle({-1, 0.5, 2}, -1.1);
  EXPECT_NEAR((sail::calcRotationFromQuaternion(sail::multiplyQuaternions(a, b)) -
               sail::calcRotationFromQuaternion(a) * sail::calcRotationFromQuaternion(b))
                  .norm(),
              0.0, 1e-14);
}

TEST(ControlQuaternion, ErrorQuaternionKnownRotations) {
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  // Desired 30 deg, current 50 deg about z: error 20 deg about z.
  Eigen::Vector4d qe = sail::calcErrorQuaternion(axisAngle(z, kPi / 6), axisAngle(z, 5 * kPi / 18));
  EXPECT_NEAR((qe - axisAngle(z, kPi / 9)).norm(), 0.0, 1e-15);
  // Long way: desired +170 deg, current -170 deg: the short error is +20 deg, not -340 deg.
  qe = sail::calcErrorQuaternion(axisAngle(z, 17 * kPi / 18), axisAngle(z, -17 * kPi / 18));
  EXPECT_GT(qe[0], 0.0);
  EXPECT_NEAR((qe - axisAngle(z, kPi / 9)).norm(), 0.0, 1e-14);
  EXPECT_NEAR(2 * qe[3], 2 * std::sin(kPi / 18), 1e-14);
  // The sign of either input does not matter.
  const Eigen::Vector4d qd = axisAngle({1, -2, 0.5}, 2.0), q = axisAngle({0.3, 1, -1}, -2.5);
  const Eigen::Vector4d e1 = sail::calcErrorQuaternion(qd, q);
  EXPECT_NEAR((sail::calcErrorQuaternion(-qd, q) - e1).norm(), 0.0, 1e-15);
  EXPECT_NEAR((sail::calcErrorQuaternion(qd, -q) - e1).norm(), 0.0, 1e-15);
  // It is Eq. 23, i.e. R(q_e) = R(q_d)^T R(q), in the body frame.
  EXPECT_NEAR(
      (sail::calcRotationFromQuaternion(e1) -
       sail::calcRotationFromQuaternion(qd).transpose() * sail::calcRotationFromQuaternion(q))
          .norm(),
      0.0, 1e-14);
  // Eq. 23 as the paper writes it (matrix form).
  const double etad = qd[0], eta = q[0];
  const Eigen::Vector3d epsd = qd.tail<3>(), eps = q.tail<3>();
  Eigen::Vector4d eq23;
  eq23 << epsd.dot(eps) + etad * eta, etad * eps - epsd.cross(eps) - eta * epsd;
  if (eq23[0] < 0) eq23 = -eq23;
  EXPECT_NEAR((eq23 - e1).norm(), 0.0, 1e-15);
  EXPECT_THROW(sail::calcErrorQuaternion(Eigen::Vector4d::Zero(), q), std::invalid_argument);
}

TEST(ControlQuaternion, Euler123RoundTrip) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int c = 0; c < 200; ++c) {
    const Eigen::Vector3d th(kPi * u(rng), 0.49 * kPi * u(rng), kPi * u(rng));
    const Eigen::Vector4d q = sail::calcQuaternionFromEuler123(th);
    const Eigen::Matrix3d Rexp = elementary(0, th[0]) * elementary(1, th[1]) * elementary(2, th[2]);
    EXPECT_NEAR((sail::calcRotationFromQuaternion(q) - Rexp).norm(), 0.0, 1e-14);
    EXPECT_NEAR((sail::calcEuler123FromQuaternion(q) - th).norm(), 0.0, 1e-12);
  }
  // The paper's target attitude.
  const Eigen::Vector3d target(kPi / 3, -kPi / 3, -kPi / 4);
  EXPECT_NEAR(
      (sail::calcEuler123FromQuaternion(sail::calcQuaternionFromEuler123(target)) - target).norm(),
      0.0, 1e-14);
}

// --- sensors and laws ------------------------------------------------------------------------

TEST(ControlLaws, AttitudeLawHandComputed) {
  const sail::ControlModel m = paperRigid();
  const sail::Gains g;  // k = 5, k' = 2500
  sail::SensorInput in;
  in.eta.resize(0);
  in.etaDot.resize(0);
  in.q_IB = axisAngle(Eigen::Vector3d::UnitX(), 0.2);
  in.w_IB_B = Eigen::Vector3d(0.01, 0, 0);
  const sail::Measurements meas = sail::calcMeasurements(m, in);
  EXPECT_NEAR((meas.Ry - Eigen::Vector3d(2 * std::sin(0.1), 0, 0)).norm(), 0.0, 1e-15);
  const double Tx = -5 * 2 * std::sin(0.1) - 2500 * 0.01;
  // Roll torque by vanes 2 and 4 pushing along +-K z: z = [0 0 0 Tx/2L 0 0 0 -Tx/2L].
  sail::Vector8d expected = sail::Vector8d::Zero();
  expected[3] = Tx / (2 * kLb);
  expected[7] = -Tx / (2 * kLb);
  EXPECT_NEAR((sail::calcAttitudeLaw(m, g, meas) - expected).norm(), 0.0, 1e-15);

  // Yaw rate only: T = -k' w3, shared by the four f2 forces.
  in.q_IB = Eigen::Vector4d(1, 0, 0, 0);
  in.w_IB_B = Eigen::Vector3d(0, 0, 0.002);
  const sail::Vector8d z = sail::calcAttitudeLaw(m, g, sail::calcMeasurements(m, in));
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(z[2 * i], -5.0 / (4 * kLb), 1e-15);
    EXPECT_NEAR(z[2 * i + 1], 0.0, 1e-15);
  }
}

TEST(ControlLaws, VibrationLawsHandComputedRigid) {
  const sail::ControlModel m = paperRigid();
  const sail::Gains g;
  const double kv = 2500 / (2 * kLb * kLb);
  EXPECT_NEAR(g.effectiveKv(kLb), kv, 1e-15);
  EXPECT_NEAR(kv, 0.1111111111, 1e-9);  // docs/theory.md section 7
  sail::SensorInput in;
  in.eta.resize(0);
  in.etaDot.resize(0);
  in.v_IB_B = Eigen::Vector3d(0.001, 0, 0);
  in.w_IB_B = Eigen::Vector3d(0, 0, 0.002);
  const sail::Measurements meas = sail::calcMeasurements(m, in);
  // y' = B_U^T v + B_Theta^T w: the f2 directions of vanes 2 and 4 are -x1 and +x1.
  sail::Vector8d yDot;
  yDot << 0.002 * kLb, 0, -0.001 + 0.002 * kLb, 0, 0.002 * kLb, 0, 0.001 + 0.002 * kLb, 0;
  EXPECT_NEAR((meas.y_dot - yDot).norm(), 0.0, 1e-15);
  // av1 subtracts the hub velocity (= CM velocity here): z_f2 = -k_v L w3.
  sail::Vector8d expected = sail::Vector8d::Zero();
  for (int i = 0; i < 4; ++i) expected[2 * i] = -kv * 0.002 * kLb;
  EXPECT_NEAR((sail::calcAv1Law(m, g, meas) - expected).norm(), 0.0, 1e-15);
  EXPECT_NEAR((sail::calcAv2Law(m, g, meas, in.v_IB_B) - expected).norm(), 0.0, 1e-15);
  // av2 with a zero trajectory-velocity estimate feeds the whole y' back.
  EXPECT_NEAR((sail::calcAv2Law(m, g, meas, Eigen::Vector3d::Zero()) + kv * yDot).norm(), 0.0,
              1e-15);
  // An explicit k_v overrides the default.
  sail::Gains g2;
  g2.kV = 2500;
  EXPECT_NEAR((sail::calcAv1Law(m, g2, meas) - expected * 2500 / kv).norm(), 0.0, 1e-10);
  // Same rigid roll and pitch damping as the attitude law: k_v B_Th B_Th^T = k' diag(1, 1, 2).
  const Eigen::Matrix3d Dav = kv * m.B_Theta * m.B_Theta.transpose();
  EXPECT_NEAR((Dav - 2500 * Eigen::Vector3d(1, 1, 2).asDiagonal().toDenseMatrix()).norm(), 0.0,
              1e-9);
}

TEST(ControlLaws, ElasticTermsMatchDesignForms) {
  // One-mode model with arbitrary B_hat and S_U rows; the expected values use the forms of
  // docs/theory.md section 7 (y~' = B_Th^T w + (B_hat^T - B_U^T S_U) eta'), not the code's.
  sail::ControlModel m = paperRigid();
  m.omega = Eigen::VectorXd::Constant(1, 0.25);
  m.zeta = Eigen::VectorXd::Zero(1);
  m.B_hat.resize(1, 8);
  m.B_hat << 0.03, -0.01, 0.02, 0.05, -0.04, 0.01, 0.0, -0.02;
  m.S_U.resize(3, 1);
  m.S_U << 0.002, -0.001, 0.004;
  m.S_Theta = Eigen::MatrixXd::Zero(3, 1);
  const sail::Gains g;
  const double kv = g.effectiveKv(kLb);
  sail::SensorInput in;
  in.q_IB_desired = axisAngle({0, 1, 0}, 0.3);
  in.q_IB = axisAngle({1, 1, 0}, 0.1);
  in.w_IB_B = Eigen::Vector3d(1e-3, -2e-3, 5e-4);
  in.v_IB_B = Eigen::Vector3d(0.01, 0.02, -0.03);
  in.eta = Eigen::VectorXd::Constant(1, 0.7);
  in.etaDot = Eigen::VectorXd::Constant(1, -0.2);
  const sail::Measurements meas = sail::calcMeasurements(m, in);
  const Eigen::Vector3d twoEps = 2 * sail::calcErrorQuaternion(in.q_IB_desired, in.q_IB).tail<3>();
  const sail::Vector8d b = m.B_hat.row(0).transpose();
  const Eigen::Vector3d Ry = twoEps + m.R * b * 0.7;
  EXPECT_NEAR((meas.Ry - Ry).norm(), 0.0, 1e-15);
  EXPECT_NEAR((meas.Ry_dot - (in.w_IB_B + m.R * b * -0.2)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((meas.v_hub_B - (in.v_IB_B + m.S_U * -0.2)).norm(), 0.0, 1e-15);

  const sail::Vector8d zAtt = m.R.transpose() * (-5 * Ry - 2500 * (in.w_IB_B + m.R * b * -0.2));
  EXPECT_NEAR((sail::calcAttitudeLaw(m, g, meas) - zAtt).norm(), 0.0, 1e-13);
  const sail::Vector8d yt1 =
      m.B_Theta.transpose() * in.w_IB_B +
      (b - m.B_U.transpose() * m.S_U.col(0)) * -0.2;  // docs/theory.md section 7
  EXPECT_NEAR((sail::calcAv1Law(m, g, meas) - (-5 * m.R.transpose() * Ry - kv * yt1)).norm(), 0.0,
              1e-15);
  const sail::Vector8d yt2 = m.B_Theta.transpose() * in.w_IB_B + b * -0.2;  // Eq. 30
  EXPECT_NEAR(
      (sail::calcAv2Law(m, g, meas, in.v_IB_B) - (-5 * m.R.transpose() * Ry - kv * yt2)).norm(),
      0.0, 1e-15);
  for (auto t :
       {sail::ControllerType::Attitude, sail::ControllerType::Av1, sail::ControllerType::Av2}) {
    EXPECT_EQ(sail::parseControllerType(sail::toString(t)), t);
  }
}

TEST(ControlLaws, ErrorsNameTheProblem) {
  const sail::ControlModel m = paperRigid();
  sail::SensorInput in;
  in.eta = Eigen::VectorXd::Zero(2);
  in.etaDot = Eigen::VectorXd::Zero(2);
  try {
    sail::calcMeasurements(m, in);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("expected N = 0"), std::string::npos);
  }
  try {
    sail::parseControllerType("pid");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("attitude, av1, av2"), std::string::npos);
  }
  sail::Gains g;
  g.k = -1;
  EXPECT_THROW(g.validate(), std::invalid_argument);
  sail::ControlModel bad = m;
  bad.B_hat.resize(3, 8);
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  sail::SensorNoiseOptions n;
  n.rateSigma = -1;
  EXPECT_THROW(sail::SensorNoise s(n), std::invalid_argument);
}

// --- noise and estimator ---------------------------------------------------------------------

TEST(ControlSensors, NoiseIsSeededWithBias) {
  sail::SensorNoiseOptions o;
  o.rateSigma = 1e-4;
  o.rateBias = 3e-4;
  o.seed = 99;
  sail::SensorNoise a(o), b(o);
  const int n = 20000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    sail::Measurements ma, mb;
    a.apply(ma);
    b.apply(mb);
    ASSERT_EQ(ma.Ry_dot, mb.Ry_dot);            // same seed, same sequence
    EXPECT_EQ(ma.Ry, Eigen::Vector3d::Zero());  // other groups untouched
    sum += ma.Ry_dot[1];
    sum2 += ma.Ry_dot[1] * ma.Ry_dot[1];
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 3e-4, 5 * 1e-4 / std::sqrt(n));
  EXPECT_NEAR(sd, 1e-4, 0.05e-4);
}

// The generator state is the whole generator: restoring it mid-sequence continues the sequence.
TEST(ControlSensors, GeneratorStateRestoresTheSequence) {
  sail::SensorNoiseOptions o;
  o.attitudeSigma = 1.0;
  o.seed = 12345;
  sail::SensorNoise a(o);
  for (int i = 0; i < 37; ++i) a.drawNormal();
  const sail::NoiseGeneratorState mid = a.getGeneratorState();
  std::vector<double> next;
  for (int i = 0; i < 50; ++i) next.push_back(a.drawNormal());
  sail::SensorNoise b(o);
  EXPECT_EQ(b.getGeneratorState(), sail::SensorNoise::seededState(12345));
  b.setGeneratorState(mid);
  for (int i = 0; i < 50; ++i) ASSERT_EQ(b.drawNormal(), next[static_cast<std::size_t>(i)]);
  EXPECT_NE(sail::SensorNoise::seededState(1), sail::SensorNoise::seededState(2));
}

TEST(ControlEstimator, ComplementaryFormIsExactForRigidMotion) {
  // Rigid sail under a constant vane force F plus constant SRP acceleration a: the hub
  // velocity is v0 + (F/m + a) t; the estimate must track the trajectory velocity.
  const double m = 390.5376;
  sail::EstimatorOptions o;
  o.cutoffFrequency = 0.01;
  sail::TrajectoryVelocityEstimator est(m, o);
  const Eigen::Vector3d v0(0.01, -0.02, 0.0), F(1e-3, 2e-3, -4e-3);
  est.reset(v0);
  const double dt = 0.1;
  Eigen::Vector3d v = v0;
  for (int k = 1; k <= 2000; ++k) {
    v += dt * F / m;
    const Eigen::Vector3d e = est.update(dt, F, v);
    ASSERT_NEAR((e - v).norm(), 0.0, 1e-15) << "step " << k;
  }
  // Now add the constant SRP acceleration a (not seen by the vane integral): the low-pass
  // part sees the ramp a t and lags it. Exact discretisation x_k+1 = x_k + A (u_k+1 - x_k),
  // A = 1 - exp(-w_c dt): lag e_k = a dt (1 - A)/A (1 - (1 - A)^k), tending to
  // a dt/(exp(w_c dt) - 1) = a/w_c - a dt/2 + O(dt^2), the ramp lag a/(2 pi f_c) of the
  // continuous filter less half a sample.
  const Eigen::Vector3d a(2e-4, -1e-4, -2.6e-4);
  sail::TrajectoryVelocityEstimator drift(m, o);
  drift.reset(v0);
  const double wc = 2 * kPi * o.cutoffFrequency, A = 1 - std::exp(-wc * dt);
  v = v0;
  Eigen::Vector3d e = v0;
  const int kSteps = 2000;  // 200 s = 12.6 time constants
  for (int k = 1; k <= kSteps; ++k) {
    v += dt * (F / m + a);
    e = drift.update(dt, F, v);
    const double lag = dt * (1 - A) / A * (1 - std::pow(1 - A, k));
    ASSERT_NEAR((v - e - a * lag).norm(), 0.0, 1e-14) << "step " << k;
  }
  EXPECT_NEAR((v - e).norm(), a.norm() * (1 / wc - dt / 2), 1e-3 * a.norm() / wc);
  EXPECT_NEAR((v - e).normalized().dot(a.normalized()), 1.0, 1e-12);
  // The literal form low-passes the whole hub velocity: a step in the hub velocity reaches the
  // estimate as 1 - exp(-2 pi f_c t).
  o.complementary = false;
  sail::TrajectoryVelocityEstimator lit(m, o);
  lit.reset(Eigen::Vector3d::Zero());
  for (int k = 1; k <= 100; ++k)
    e = lit.update(dt, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX());
  EXPECT_NEAR(e[0], 1 - std::exp(-2 * kPi * 0.01 * 10.0), 1e-14);
  EXPECT_THROW(sail::TrajectoryVelocityEstimator(0.0), std::invalid_argument);
  o.cutoffFrequency = 0;
  EXPECT_THROW(sail::TrajectoryVelocityEstimator(m, o), std::invalid_argument);
}

}  // namespace
