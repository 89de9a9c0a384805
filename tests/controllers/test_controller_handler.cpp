// The Simbody sample-and-hold controller on a FlexibleSail built from the plugin's synthetic
// model: laws and allocation wired to the State, angles and z written, updates at k / rate.
#include <Simbody.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sail/controllers/controllers.h"
#include "sail/geometry/constants.h"
#include "sail/simbody_sail/synthetic_model.h"

namespace {

using sail::kPi;

struct System {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  SimTK::MobilizedBody::Free body;
  sail::FlexibleSail sail;
  sail::CollocatedController* controller = nullptr;  // owned by system
  SimTK::State state;

  System(const sail::ModalModel& model, const sail::ControllerOptions& co,
         const sail::FlexibleSailOptions& so = {})
      : body(sail::FlexibleSail::makeSailBody(matter.updGround(), model)),
        sail(forces, body, model, so) {
    controller = new sail::CollocatedController(sail, co);
    system.addEventHandler(controller);
    state = system.realizeTopology();
    system.realizeModel(state);
    system.realize(state, SimTK::Stage::Velocity);
  }
};

sail::ModalModel smallModel() {
  sail::SyntheticSailParams p;
  p.numModes = 4;
  return sail::makeSyntheticSailModel(p);
}

TEST(ControllerHandler, InitialUpdateWritesLawAndAllocation) {
  const sail::ModalModel model = smallModel();
  sail::ControllerOptions co;
  const Eigen::Vector3d target(0.1, -0.1, 0.05);
  co.q_IB_desired = sail::calcQuaternionFromEuler123(target);
  System sys(model, co);
  sys.controller->update(sys.state);
  const sail::ControllerUpdate& u = sys.controller->getLastUpdate();
  EXPECT_EQ(u.time, 0.0);
  // At rest, undeformed, q = 1: q_e = q_d^-1, so R y = -2 eps_d and z = R^T k 2 eps_d.
  const sail::ControlModel cm = sail::ControlModel::fromModalModel(model);
  const sail::Vector8d zExpected = cm.R.transpose() * (5.0 * 2.0 * co.q_IB_desired.tail<3>());
  EXPECT_NEAR((u.zCommanded - zExpected).norm(), 0.0, 1e-15);
  // Written into the State: angles and z.
  sys.system.realize(sys.state, SimTK::Stage::Velocity);
  EXPECT_EQ(sys.sail.getVaneAngles(sys.state), u.alpha);
  EXPECT_EQ(sys.sail.getCommandedForces(sys.state), u.zCommanded);
  // The plugin's vane forces at those angles are the allocation's achieved forces.
  const sail::VaneForces f = sys.sail.getVaneForces(sys.state);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(f[3 * i + 1], u.zAchieved[2 * i], 1e-15);
    EXPECT_NEAR(f[3 * i + 2], u.zAchieved[2 * i + 1], 1e-15);
  }
  EXPECT_NEAR((u.residual - (u.zCommanded - u.zAchieved)).norm(), 0.0, 1e-18);
  // k = 5 N m far exceeds what the vanes can do: saturated, residual reported.
  EXPECT_GT(u.residual.norm(), 1e-3);
  EXPECT_LE(u.zAchieved.cwiseAbs().maxCoeff(),
            2 * sail::kSolarPressure1AU * sail::kPaperVaneArea + 1e-15);
}

TEST(ControllerHandler, PeriodicUpdatesAtTheRightTimes) {
  const sail::ModalModel model = smallModel();
  for (sail::ControllerType t :
       {sail::ControllerType::Attitude, sail::ControllerType::Av1, sail::ControllerType::Av2}) {
    sail::ControllerOptions co;
    co.type = t;
    co.rate = 10.0;
    co.keepLog = true;
    co.exactTrajectoryVelocity = false;  // av2 runs the estimator
    co.q_IB_desired =
        sail::calcQuaternionFromEuler123(Eigen::Vector3d(kPi / 3, -kPi / 3, -kPi / 4));
    System sys(model, co);
    SimTK::RungeKuttaMersonIntegrator integ(sys.system);
    integ.setAccuracy(1e-8);
    SimTK::TimeStepper ts(sys.system, integ);
    ts.initialize(sys.state);
    ts.stepTo(1.05);
    // Simbody fires a periodic event at the start time too: t_k = k / rate, k = 0..10.
    const auto& log = sys.controller->getLog();
    ASSERT_EQ(log.size(), 11u) << sail::toString(t);
    for (std::size_t k = 0; k < log.size(); ++k) {
      EXPECT_NEAR(log[k].time, 0.1 * static_cast<double>(k), 1e-12);
      EXPECT_TRUE(log[k].zCommanded.allFinite());
      EXPECT_TRUE(log[k].v_traj_B.allFinite());
    }
    const SimTK::State& s = integ.getState();
    EXPECT_EQ(sys.sail.getVaneAngles(s), log.back().alpha);
    EXPECT_EQ(sys.sail.getCommandedForces(s), log.back().zCommanded);
    EXPECT_EQ(sys.controller->getNumUpdates(), 11);
    // Vane rate between the first two updates is the angle change over the period.
    EXPECT_NEAR(log[1].maxVaneRate, (log[1].alpha - log[0].alpha).cwiseAbs().maxCoeff() / 0.1,
                1e-9);
  }
}

// All the controller's memory is in the State: two continuations from the same saved State,
// the second made by a handler whose scratch has already run far past that State, agree bit
// for bit (av2 with the estimator and sensor noise, the most stateful configuration).
TEST(ControllerHandler, MemoryLivesInTheState) {
  const sail::ModalModel model = smallModel();
  sail::ControllerOptions co;
  co.type = sail::ControllerType::Av2;
  co.exactTrajectoryVelocity = false;
  co.noise.rateSigma = 1e-5;
  co.noise.tipVelocitySigma = 1e-6;
  co.noise.seed = 7;
  co.q_IB_desired = sail::calcQuaternionFromEuler123(Eigen::Vector3d(0.3, -0.2, 0.1));
  System sys(model, co);
  SimTK::RungeKuttaMersonIntegrator integ(sys.system);
  integ.setAccuracy(1e-8);
  SimTK::TimeStepper ts(sys.system, integ);
  ts.initialize(sys.state);
  ts.stepTo(0.55);
  const SimTK::State saved = integ.getState();
  // Memory after the updates at 0, 0.1, ..., 0.5.
  const SimTK::Vector m = sys.controller->getMemory(saved);
  using L = sail::ControllerMemoryLayout;
  ASSERT_EQ(m.size(), L::kSize);
  EXPECT_EQ(sys.controller->getNumUpdates(saved), 6);
  EXPECT_NEAR(m[L::kLastTime], 0.5, 1e-12);
  for (int k = 0; k < 8; ++k) {  // the generator words are exact 32-bit integers
    EXPECT_EQ(m[L::kNoise + k], std::floor(m[L::kNoise + k]));
    EXPECT_LT(m[L::kNoise + k], 4294967296.0);
  }
  EXPECT_GT(
      Eigen::Vector3d(m[L::kVaneIntegral], m[L::kVaneIntegral + 1], m[L::kVaneIntegral + 2]).norm(),
      0.0);

  auto continueFrom = [&](const SimTK::State& s0) {
    SimTK::RungeKuttaMersonIntegrator in2(sys.system);
    in2.setAccuracy(1e-8);
    SimTK::TimeStepper ts2(sys.system, in2);
    ts2.initialize(s0);
    ts2.stepTo(1.25);
    return in2.getState();
  };
  const SimTK::State a = continueFrom(saved);
  const sail::ControllerUpdate lastA = sys.controller->getLastUpdate();
  const SimTK::State b = continueFrom(saved);  // the handler has now seen t = 1.2 already
  const sail::ControllerUpdate lastB = sys.controller->getLastUpdate();
  EXPECT_EQ(lastA.time, lastB.time);
  EXPECT_EQ(lastA.zCommanded, lastB.zCommanded);
  EXPECT_EQ(lastA.v_traj_B, lastB.v_traj_B);
  EXPECT_EQ(sys.sail.getVaneAngles(a), sys.sail.getVaneAngles(b));
  EXPECT_EQ(sys.controller->getMemory(a)[L::kUpdates], 13.0);
  for (int k = 0; k < L::kSize; ++k)
    EXPECT_EQ(sys.controller->getMemory(a)[k], sys.controller->getMemory(b)[k]) << "entry " << k;
  for (int k = 0; k < a.getNY(); ++k) ASSERT_EQ(a.getY()[k], b.getY()[k]) << "y " << k;
}

// The memory variable invalidates only Stage::Report: writing it leaves the dynamics realized.
TEST(ControllerHandler, MemoryInvalidatesOnlyReport) {
  const sail::ModalModel model = smallModel();
  System sys(model, sail::ControllerOptions{});
  sys.system.realize(sys.state, SimTK::Stage::Acceleration);
  SimTK::Vector m = sys.controller->getMemory(sys.state);
  m[sail::ControllerMemoryLayout::kLastTime] = 3.0;
  sys.controller->setMemory(sys.state, m);
  EXPECT_EQ(sys.state.getSystemStage(), SimTK::Stage::Acceleration);
  EXPECT_EQ(sys.controller->getMemory(sys.state)[sail::ControllerMemoryLayout::kLastTime], 3.0);
  EXPECT_THROW(sys.controller->setMemory(sys.state, SimTK::Vector(3, 0.0)), std::invalid_argument);
}

TEST(ControllerHandler, RejectsBadOptions) {
  const sail::ModalModel model = smallModel();
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter(system);
  SimTK::GeneralForceSubsystem forces(system);
  SimTK::MobilizedBody::Free body = sail::FlexibleSail::makeSailBody(matter.updGround(), model);
  sail::FlexibleSail sailForce(forces, body, model);
  sail::ControllerOptions co;
  co.rate = 0;
  try {
    sail::CollocatedController c(sailForce, co);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rate"), std::string::npos);
  }
  co = {};
  co.gains.kPrime = -1;
  EXPECT_THROW(sail::CollocatedController(sailForce, co), std::invalid_argument);
}

}  // namespace

namespace {

// K_i frames by hand (docs/theory.md section 3): columns K x = d_i, K y = z x d_i, K z = B z.
Eigen::Matrix3d handR_BK(int vane) {
  const double ang = kPi / 2 * (vane - 1);
  const Eigen::Vector3d x(std::cos(ang), std::sin(ang), 0), z(0, 0, 1);
  Eigen::Matrix3d R;
  R << x, z.cross(x), z;
  return R;
}

// At 2 AU the pressure is P0/4. The handler allocates at the nominal P0 and rescales; what it
// reports (zAchieved) must be what the plugin then applies at P(t), and the angles must be
// those an allocator built for the actual pressure finds for the same demand.
TEST(ControllerHandler, PressureScalingAtTwoAu) {
  const sail::ModalModel model = smallModel();
  const double P0 = sail::kSolarPressure1AU, Av = model->vane_area;
  const double P = P0 / 4;  // 1/r^2 at 2 AU
  sail::FlexibleSailOptions so;
  so.sun.pressure = P0;
  so.sun.distanceAU_of_t = [](double) { return 2.0; };
  so.sun.s_I = Eigen::Vector3d(0.3, -0.2, 0.93).normalized();
  // A demand inside the 2 AU envelope: the attitude law's z for a small target, with k chosen
  // so that the largest component is 0.3 of one vane's largest force 2 P A_v.
  sail::ControllerOptions co;
  co.q_IB_desired = sail::calcQuaternionFromEuler123(Eigen::Vector3d(0.02, -0.03, 0.01));
  const sail::ControlModel cm = sail::ControlModel::fromModalModel(model);
  const sail::Vector8d zUnit = cm.R.transpose() * (2.0 * co.q_IB_desired.tail<3>());
  co.gains.k = 0.3 * 2 * P * Av / zUnit.cwiseAbs().maxCoeff();
  System sys(model, co, so);
  sys.system.realize(sys.state, SimTK::Stage::Velocity);
  ASSERT_NEAR(sys.sail.getOptions().sun.calcPressure(0.0), P, 1e-20);
  sys.controller->update(sys.state);
  const sail::ControllerUpdate& u = sys.controller->getLastUpdate();
  ASSERT_NEAR((u.zCommanded - co.gains.k * zUnit).norm(), 0.0, 1e-15);

  // The plugin's vane forces at the written angles, at the actual pressure.
  sys.system.realize(sys.state, SimTK::Stage::Velocity);
  const sail::VaneForces f = sys.sail.getVaneForces(sys.state);
  const Eigen::Vector3d s_B = sys.sail.getSunDirection_B(sys.state);
  sail::VaneAllocationOptions ao;
  ao.pressure = P;
  ao.vaneArea = Av;
  double achieved = 0;
  for (int i = 0; i < 4; ++i) {
    SCOPED_TRACE("vane " + std::to_string(i + 1));
    EXPECT_NEAR(f[3 * i + 1], u.zAchieved[2 * i], 1e-12 * 2 * P * Av);
    EXPECT_NEAR(f[3 * i + 2], u.zAchieved[2 * i + 1], 1e-12 * 2 * P * Av);
    // The ideal reflector at P by hand, with the Sun in this vane's frame.
    const Eigen::Vector3d s_K = handR_BK(i + 1).transpose() * s_B;
    const double a1 = u.alpha[2 * i], a2 = u.alpha[2 * i + 1];
    const Eigen::Vector3d n(std::sin(a2), -std::sin(a1) * std::cos(a2),
                            std::cos(a1) * std::cos(a2));
    const double sn = s_K.dot(n);
    EXPECT_NEAR((f.segment<3>(3 * i) - (-2 * P * Av * sn * std::abs(sn) * n)).norm(), 0.0,
                1e-12 * 2 * P * Av);
    // Allocating at P directly gives the same angles and forces.
    sail::VaneAllocator ref(ao);
    const sail::VaneSolution r =
        ref.solve(s_K, u.zCommanded.segment<2>(2 * i), Eigen::Vector2d::Zero());
    EXPECT_NEAR((u.alpha.segment<2>(2 * i) - r.alpha).norm(), 0.0, 1e-7);
    EXPECT_NEAR((u.zAchieved.segment<2>(2 * i) - r.lateral).norm(), 0.0, 1e-9 * 2 * P * Av);
    achieved += u.zAchieved.segment<2>(2 * i).norm();
  }
  EXPECT_GT(achieved, 0.1 * 2 * P * Av);  // the vanes do push (not a zero-force test)
  EXPECT_LE(u.zAchieved.cwiseAbs().maxCoeff(), 2 * P * Av * (1 + 1e-12));
}

// av2 with the trajectory-velocity estimator (Eq. 36-38) wired through the handler, on a rigid
// sail (mode shapes zero) drifting under membrane SRP: the hub velocity is v0 + a t, with the
// vanes edge-on (no attitude error: z = 0). The estimate's low-pass part sees the ramp a t and
// lags it. For the exact discretisation used (x_k+1 = x_k + A (u_k+1 - x_k), A = 1 -
// exp(-w_c dt), w_c = 2 pi f_c, the estimator reset to the hub velocity at the first update)
// the lag after k updates is e_k = a dt (1 - A)/A (1 - (1 - A)^k), which tends to
// a dt / (exp(w_c dt) - 1) = a / w_c - a dt / 2 + O(dt^2): the continuous ramp lag a/(2 pi f_c).
TEST(ControllerHandler, Av2EstimatorLagsTheSrpDriftByTheFilterLag) {
  sail::SyntheticSailParams p;
  p.numModes = 1;
  p.shapeScale = 0.0;  // rigid: every modal matrix is zero
  const sail::ModalModel model = sail::makeSyntheticSailModel(p);
  const double fc = 0.02, rate = 10.0, dt = 1.0 / rate;
  sail::ControllerOptions co;
  co.type = sail::ControllerType::Av2;
  co.exactTrajectoryVelocity = false;
  co.estimator.cutoffFrequency = fc;
  co.rate = rate;
  co.keepLog = true;
  System sys(model, co);
  const Eigen::Vector3d v0(0.01, -0.02, 0.005);
  sys.body.setUToFitLinearVelocity(sys.state, SimTK::Vec3(v0[0], v0[1], v0[2]));
  sys.system.realize(sys.state, SimTK::Stage::Velocity);
  SimTK::RungeKuttaMersonIntegrator integ(sys.system);
  integ.setAccuracy(1e-9);
  SimTK::TimeStepper ts(sys.system, integ);
  ts.initialize(sys.state);
  const double T = 60.0;  // 7.5 filter time constants
  ts.stepTo(T + dt / 2);  // updates at 0, dt, ..., T; the first turns the vanes edge-on
  const double tEnd = integ.getTime();
  SimTK::State sT = integ.getState();
  sys.system.realize(sT, SimTK::Stage::Velocity);
  const sail::SailOutputs oT = sys.sail.calcOutputs(sT);
  // The drift acceleration: the net SRP force, membranes only (vanes edge-on), over the mass.
  const Eigen::Vector3d a = oT.force_B / model->mass;  // B = I here (no rotation)
  ASSERT_GT(a.norm(), 1e-4);                           // P A / m = 2.7e-4 m/s^2
  ASSERT_LT(oT.vaneForces_K.norm(), 1e-6 * oT.force_B.norm());
  ASSERT_LT(oT.w_IB_B.norm(), 1e-9);
  // The simulated CM velocity is the ramp v0 + a t (the premise of the check below).
  ASSERT_NEAR((oT.v_IB_B - (v0 + a * tEnd)).norm(), 0.0, 1e-6 * (a * tEnd).norm());

  const double wc = 2 * kPi * fc, A = 1 - std::exp(-wc * dt);
  const auto& log = sys.controller->getLog();
  ASSERT_EQ(log.size(), static_cast<std::size_t>(std::lround(T * rate)) + 1);
  for (std::size_t k = 0; k < log.size(); ++k) {
    const double t = log[k].time;
    ASSERT_NEAR(t, dt * static_cast<double>(k), 1e-9);
    const double lag = dt * (1 - A) / A * (1 - std::pow(1 - A, static_cast<double>(k)));
    const Eigen::Vector3d expected = v0 + a * t - a * lag;
    ASSERT_NEAR((log[k].v_traj_B - expected).norm(), 0.0, 1e-3 * a.norm() * lag + 1e-9)
        << "update " << k << " at t = " << t;
  }
  // After 7.5 time constants the lag is the continuous ramp lag a/(2 pi f_c), less the
  // sample-and-hold half step a dt/2.
  const Eigen::Vector3d lagEnd = v0 + a * T - log.back().v_traj_B;
  EXPECT_NEAR(lagEnd.norm(), a.norm() * (1 / wc - dt / 2), 2e-3 * a.norm() / wc);
  EXPECT_NEAR(lagEnd.normalized().dot(a.normalized()), 1.0, 1e-6);
}

}  // namespace
