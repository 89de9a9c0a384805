// Integration tests of the FlexibleSail dynamics against invariants and analytic solutions
// (docs/theory.md section 9) on synthetic models: conservation of energy and angular momentum of
// the unforced free-floating sail, torque-free axisymmetric precession, and every mode of a
// multi-mode model under constant tip forces. Long runs (10 000 s): label `integration`.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "sail/common/errors.h"
#include "sail/geometry/constants.h"
#include "sail/simbody_sail/flexible_sail.h"
#include "sail/simbody_sail/synthetic_model.h"
#include "sail_test_system.h"

namespace sail {
namespace {

using test::SailSystem;

Eigen::Vector3d toEigen(const SimTK::Vec3& v) { return {v[0], v[1], v[2]}; }
Eigen::Matrix3d toEigen(const SimTK::Rotation& R) {
  Eigen::Matrix3d M;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) M(i, j) = R[i][j];
  return M;
}

struct Drift {
  double energy = 0, modalEnergy = 0, momentum = 0;
};

// Integrates an unforced sail with initial modal and rigid motion and returns the largest
// relative drifts seen at 100 report times over [0, tEnd].
Drift runUnforced(const ModalModel& model, double tEnd, double accuracy) {
  FlexibleSailOptions opt;
  opt.membraneSrp = false;
  opt.vaneForces = false;
  SailSystem S(model, opt);
  const int N = model.numModes();
  Eigen::VectorXd eta(N), etaDot(N);
  for (int k = 0; k < N; ++k) {
    eta[k] = 0.2 * std::sin(1.0 + 3.0 * k);
    etaDot[k] = 0.2 * model->omega[k] * std::cos(2.0 + 5.0 * k);
  }
  S.sail.setEta(S.state, eta);
  S.sail.setEtaDot(S.state, etaDot);
  S.body.setQToFitRotation(S.state, SimTK::Rotation(SimTK::BodyRotationSequence, 0.4, SimTK::XAxis,
                                                    -0.3, SimTK::YAxis, 1.0, SimTK::ZAxis));
  S.body.setUToFitVelocity(
      S.state, SimTK::SpatialVec(SimTK::Vec3(2e-3, -1e-3, 3e-3), SimTK::Vec3(0.01, 0.0, -0.02)));
  SimTK::RungeKuttaMersonIntegrator integ(S.system);
  integ.setAccuracy(accuracy);
  SimTK::TimeStepper ts(S.system, integ);
  ts.initialize(S.state);

  auto modalEnergy = [&](const SimTK::State& s) {
    const SailOutputs o = S.sail.calcOutputs(s);
    return o.modalKinetic + o.modalStrain;
  };
  const SimTK::State& s0 = ts.getState();
  S.system.realize(s0, SimTK::Stage::Velocity);
  const double E0 = S.system.calcEnergy(s0) + 0.5 * S.sail.getEtaDot(s0).squaredNorm();
  const double Em0 = modalEnergy(s0);
  const Eigen::Vector3d H0 = toEigen(S.matter.calcSystemCentralMomentum(s0)[0]);
  Drift d;
  for (int i = 1; i <= 100; ++i) {
    ts.stepTo(tEnd * i / 100.0);
    const SimTK::State& s = ts.getState();
    S.system.realize(s, SimTK::Stage::Velocity);
    const double E = S.system.calcEnergy(s) + 0.5 * S.sail.getEtaDot(s).squaredNorm();
    d.energy = std::max(d.energy, std::abs(E - E0) / E0);
    d.modalEnergy = std::max(d.modalEnergy, std::abs(modalEnergy(s) - Em0) / Em0);
    const Eigen::Vector3d H = toEigen(S.matter.calcSystemCentralMomentum(s)[0]);
    d.momentum = std::max(d.momentum, (H - H0).norm() / H0.norm());
  }
  return d;
}

TEST(FlexibleSailDynamics, UnforcedSailConservesEnergyAndMomentum20Modes) {
  SyntheticSailParams p;
  p.numModes = 20;
  p.inertiaDiag = Eigen::Vector3d(196253.5, 190000.0, 380000.0);  // asymmetric: tumbling
  const Drift d = runUnforced(makeSyntheticSailModel(p), 10000.0, 1e-11);
  RecordProperty("energy_drift", sail::formatNumber(d.energy));
  RecordProperty("modal_energy_drift", sail::formatNumber(d.modalEnergy));
  RecordProperty("momentum_drift", sail::formatNumber(d.momentum));
  std::printf("20 modes, 10000 s: energy %.3g, modal energy %.3g, momentum %.3g\n", d.energy,
              d.modalEnergy, d.momentum);
  EXPECT_LT(d.energy, 1e-8);
  EXPECT_LT(d.modalEnergy, 1e-8);
  EXPECT_LT(d.momentum, 1e-8);
}

// Axisymmetric body J1 = J2 = Jt, J3: with w_B(0) = (w0, 0, w3), w_B(t) = (w0 cos lt, w0 sin lt,
// w3), l = (J3 - Jt) w3 / Jt, and R_IB(t) = Rot(h_I, |H| t / Jt) R_IB(0) Rot(z, -l t).
TEST(FlexibleSailDynamics, TorqueFreeAxisymmetricPrecession) {
  SyntheticSailParams p;
  p.numModes = 2;
  const ModalModel model = makeSyntheticSailModel(p);  // J = diag(196253.5, 196253.5, 390514.9)
  FlexibleSailOptions opt;
  opt.membraneSrp = opt.vaneForces = false;
  SailSystem S(model, opt);
  const double Jt = p.inertiaDiag[0], J3 = p.inertiaDiag[2];
  const double w0 = 2e-3, w3 = 5e-3;
  const SimTK::Rotation R0(SimTK::BodyRotationSequence, 0.2, SimTK::XAxis, 0.5, SimTK::YAxis, -0.3,
                           SimTK::ZAxis);
  S.body.setQToFitRotation(S.state, R0);
  S.body.setUToFitAngularVelocity(S.state, R0 * SimTK::Vec3(w0, 0, w3));
  SimTK::RungeKuttaMersonIntegrator integ(S.system);
  integ.setAccuracy(1e-12);
  integ.setAllowInterpolation(false);
  SimTK::TimeStepper ts(S.system, integ);
  ts.initialize(S.state);

  const double lambda = (J3 - Jt) * w3 / Jt;
  const Eigen::Matrix3d R_IB0 = toEigen(R0);
  const Eigen::Vector3d H_I = R_IB0 * Eigen::Vector3d(Jt * w0, 0, J3 * w3);
  const double precession = H_I.norm() / Jt;
  double maxW = 0, maxR = 0;
  for (double t = 500; t <= 10000; t += 500) {
    ts.stepTo(t);
    const SimTK::State& s = ts.getState();
    const Eigen::Matrix3d R_IB = toEigen(S.body.getBodyRotation(s));
    const Eigen::Vector3d w_B = R_IB.transpose() * toEigen(S.body.getBodyAngularVelocity(s));
    const Eigen::Vector3d wExp(w0 * std::cos(lambda * t), w0 * std::sin(lambda * t), w3);
    const Eigen::Matrix3d RExp =
        Eigen::AngleAxisd(precession * t, H_I.normalized()).toRotationMatrix() * R_IB0 *
        Eigen::AngleAxisd(-lambda * t, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    maxW = std::max(maxW, (w_B - wExp).norm() / wExp.norm());
    maxR = std::max(maxR, (R_IB - RExp).norm());
  }
  std::printf("precession over 10000 s (%.1f turns): rate error %.3g, attitude error %.3g\n",
              precession * 10000 / (2 * sail::kPi), maxW, maxR);
  EXPECT_LT(maxW, 1e-8);
  EXPECT_LT(maxR, 1e-7);
}

// Each of N modes under constant vane and membrane loads (Sun on +z, vanes facing it, no net
// torque): eta_k(t) = Q_k (1 - cos w_k t) / w_k^2 with Q_k = b_k . F from the model matrices.
TEST(FlexibleSailDynamics, AllModesFollowStepResponse) {
  SyntheticSailParams p;
  p.numModes = 12;
  const ModalModel model = makeSyntheticSailModel(p);
  SailSystem S(model);
  const double P = sail::kSolarPressure1AU;
  Eigen::VectorXd Q = -P * model->Q_hat.col(2);
  for (int i = 0; i < 4; ++i) Q += model->B_hat.col(3 * i + 2) * (-2.0 * P * model->vane_area);
  SimTK::RungeKuttaMersonIntegrator integ(S.system);
  integ.setAccuracy(1e-12);
  integ.setAllowInterpolation(false);
  SimTK::TimeStepper ts(S.system, integ);
  ts.initialize(S.state);
  const Eigen::ArrayXd w = model->omega.array();
  double maxErr = 0;
  for (double t = 100; t <= 2000; t += 100) {
    ts.stepTo(t);
    const Eigen::ArrayXd expected = Q.array() * (1 - (w * t).cos()) / w.square();
    // Simbody controls the error of |z| < 1 absolutely: compare with the largest amplitude.
    const double amplitude = (2 * Q.array() / w.square()).abs().maxCoeff();
    maxErr = std::max(
        maxErr, (S.sail.getEta(ts.getState()).array() - expected).abs().maxCoeff() / amplitude);
  }
  std::printf("12 modes, step response over 2000 s: max error / amplitude %.3g\n", maxErr);
  EXPECT_LT(maxErr, 1e-6);
}

}  // namespace
}  // namespace sail
