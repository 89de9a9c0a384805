// The Simbody sample-and-hold controller on a FlexibleSail built from the plugin's synthetic
// model: laws and allocation wired to the State, angles and z written, updates at k / rate.
#include <Simbody.h>
#include <gtest/gtest.h>

#include <cmath>

#include "sail/controllers.h"
#include "sail/srp.h"
#include "sail/synthetic_model.h"

namespace {

constexpr double kPi = 3.14159265358979323846;

struct System {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  SimTK::MobilizedBody::Free body;
  sail::FlexibleSail sail;
  sail::CollocatedController* controller = nullptr;  // owned by system
  SimTK::State state;

  System(const sail::ModalModel& model, const sail::ControllerOptions& co)
      : body(sail::FlexibleSail::makeSailBody(matter.updGround(), model)),
        sail(forces, body, model) {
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

TEST(ControllerHandler, FrameAndForceConventionsMatchThePlugin) {
  const sail::IdealReflector ideal;
  const Eigen::Vector3d s = Eigen::Vector3d(0.3, -0.4, 0.8).normalized();
  for (int i = 1; i <= 4; ++i) {
    EXPECT_NEAR((sail::calcR_BK_conventions(i) - sail::calcR_BK(i)).norm(), 0.0, 1e-15)
        << "vane " << i;
  }
  for (double a1 : {-1.5, -0.2, 0.0, 0.9})
    for (double a2 : {-1.2, 0.0, 0.4, 1.5707963267948966}) {
      const Eigen::Vector3d f =
          112.5 * ideal.calcTraction(sail::calcVaneNormal_K(a1, a2), s, 4.56e-6);
      EXPECT_NEAR((sail::calcIdealVaneForce_K(s, a1, a2, 4.56e-6, 112.5) - f).norm(), 0.0, 1e-18);
    }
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
  const sail::VaneForces f = sys.sail.calcVaneForces(sys.state);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(f[3 * i + 1], u.zAchieved[2 * i], 1e-15);
    EXPECT_NEAR(f[3 * i + 2], u.zAchieved[2 * i + 1], 1e-15);
  }
  EXPECT_NEAR((u.residual - (u.zCommanded - u.zAchieved)).norm(), 0.0, 1e-18);
  // k = 5 N m far exceeds what the vanes can do: saturated, residual reported.
  EXPECT_GT(u.residual.norm(), 1e-3);
  EXPECT_LE(u.zAchieved.cwiseAbs().maxCoeff(), 2 * 4.56e-6 * 112.5 + 1e-15);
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
