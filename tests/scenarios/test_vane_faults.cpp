// Faults (issue 25 item 2) in short real-sail runs (the 30-mode paper sail of the
// scenarios.export_model fixture, 8 modes kept, 1 Hz control): one run per kind class. A vane
// fault acts on the physical vane at its time (stuck: the angles do not move again; stuck_at: at
// the given angles; axis_stuck: one angle frozen, the other moving; lost: no force) and the
// controller reallocates the law's torque over the healthy vanes; a sensor fault changes the
// measurements the law sees (rate dropout: proportional law only; attitude bias: R y of the
// biased attitude).
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <string>
#include <vector>

#include "sail/controllers/control.h"
#include "sail/modal_model/modal_model.h"
#include "sail/scenarios/run_status.h"
#include "sail/scenarios/scenario_config.h"
#include "sail/scenarios/simulation.h"

namespace {

const std::string kModel = std::string(SAIL_BINARY_DIR) + "/tests/scenario_paper_30.h5";
constexpr double kFaultTime = 20.0, kEnd = 60.0;

sail::ScenarioConfig config(const std::string& controller, const std::string& faults) {
  return sail::parseScenario("name: faults\nmodel: {file: " + kModel +
                                 ", modes: 8}\ncontrollers: [" + controller +
                                 "]\ncontrol: {rate_hz: 1}\nsimulation: {duration_s: 100}\n"
                                 "faults: " +
                                 faults + "\n",
                             "faults.yaml", ".");
}

struct Trace {
  std::vector<double> t;
  std::vector<sail::VaneAngles> alpha;
  std::vector<sail::VaneForces> force;
};

// Runs to kEnd, sampling the angles and vane forces every second. An event due at the end of an
// advanceTo (the fault at 20 s, the update at 60 s) fires at the start of the next one, so the
// samples at 21 s and later are the first after the fault.
Trace run(sail::Simulation& sim) {
  Trace tr;
  sim.initialize();
  for (double t = 1; t <= kEnd; t += 1) {
    EXPECT_EQ(sim.advanceTo(t), sail::RunStatus::Completed);
    sim.getSystem().realize(sim.getState(), SimTK::Stage::Dynamics);
    tr.t.push_back(sim.time());
    tr.alpha.push_back(sim.getSail().getVaneAngles(sim.getState()));
    tr.force.push_back(sim.getSail().getVaneForces(sim.getState()));
  }
  return tr;
}

// The controller's last torque equals the law's (B_Theta zAllocated = B_Theta zCommanded): the
// reallocation moved the faulty vane's share onto the healthy ones.
void expectTorqueReallocated(const sail::Simulation& sim) {
  const sail::ControllerUpdate& u = sim.getController()->getLastUpdate();
  const sail::Matrix3x8& B = sim.getController()->getControlModel().B_Theta;
  const Eigen::Vector3d T = B * u.zCommanded;
  ASSERT_GT(T.norm(), 0.0);
  EXPECT_LT((B * u.zAllocated - T).norm(), 1e-9 * T.norm());
}

}  // namespace

TEST(VaneFaults, StuckVaneDoesNotMoveAndTheOthersTakeOverItsTorque) {
  const sail::ModalModel model = sail::readModalModel(kModel);
  sail::Simulation sim(config("av1", "[{vane: 2, kind: stuck, time_s: 20}]"), model,
                       sail::ControllerType::Av1, kModel);
  const Trace tr = run(sim);
  const size_t f = static_cast<size_t>(kFaultTime);  // sample at t = 21
  double moved = 0, others = 0;
  for (size_t k = f; k < tr.t.size(); ++k) {
    moved = std::max(moved, (tr.alpha[k].segment<2>(2) - tr.alpha[f].segment<2>(2)).norm());
    others = std::max(others, (tr.alpha[k].segment<2>(0) - tr.alpha[f].segment<2>(0)).norm());
  }
  EXPECT_EQ(moved, 0.0);    // exactly: the State keeps the frozen angles
  EXPECT_GT(others, 1e-4);  // vane 1 goes on moving
  EXPECT_GT((tr.alpha[f] - tr.alpha[0]).norm(), 1e-4);  // and vane 2 moved before the fault
  EXPECT_EQ(sim.getSail().getVaneHealth(sim.getState())[1], sail::VaneHealth::Stuck);
  expectTorqueReallocated(sim);
}

TEST(VaneFaults, StuckAtGivenAngles) {
  const sail::ModalModel model = sail::readModalModel(kModel);
  sail::Simulation sim(
      config("attitude", "[{vane: 3, kind: stuck_at, time_s: 20, angles_deg: [30, -20]}]"), model,
      sail::ControllerType::Attitude, kModel);
  const Trace tr = run(sim);
  for (size_t k = static_cast<size_t>(kFaultTime); k < tr.t.size(); ++k) {
    EXPECT_EQ(tr.alpha[k][4], 30 * sail::kDegToRad);
    EXPECT_EQ(tr.alpha[k][5], -20 * sail::kDegToRad);
  }
  expectTorqueReallocated(sim);
}

TEST(VaneFaults, AxisStuckKeepsOneAngleAndMovesTheOther) {
  const sail::ModalModel model = sail::readModalModel(kModel);
  sail::Simulation sim(config("av1", "[{vane: 1, kind: axis_stuck, axis: 2, time_s: 20}]"), model,
                       sail::ControllerType::Av1, kModel);
  const Trace tr = run(sim);
  const size_t f = static_cast<size_t>(kFaultTime);  // t = 21
  double a1 = 0;
  for (size_t k = f; k < tr.t.size(); ++k) {
    EXPECT_EQ(tr.alpha[k][1], tr.alpha[f][1]);  // vane 1's alpha2 frozen
    a1 = std::max(a1, std::abs(tr.alpha[k][0] - tr.alpha[f][0]));
  }
  EXPECT_GT(a1, 1e-4);  // vane 1's alpha1 still moves
  EXPECT_EQ(sim.getSail().getVaneHealth(sim.getState())[0], sail::VaneHealth::Axis2Stuck);
  expectTorqueReallocated(sim);
}

TEST(VaneFaults, LostVaneMakesNoForce) {
  const sail::ModalModel model = sail::readModalModel(kModel);
  sail::Simulation sim(config("av2", "[{vane: 4, kind: lost, time_s: 20}]"), model,
                       sail::ControllerType::Av2, kModel);
  const Trace tr = run(sim);
  for (size_t k = 0; k < tr.t.size(); ++k) {
    const double f4 = tr.force[k].segment<3>(9).norm();
    if (tr.t[k] < kFaultTime)
      EXPECT_GT(f4, 0.0) << tr.t[k];
    else if (tr.t[k] > kFaultTime)
      EXPECT_EQ(f4, 0.0) << tr.t[k];
    EXPECT_GT(tr.force[k].segment<3>(0).norm(), 0.0);
  }
  const sail::ControllerUpdate& u = sim.getController()->getLastUpdate();
  EXPECT_EQ(u.zAchieved.segment<2>(6).norm(), 0.0);  // the allocation knows it
  expectTorqueReallocated(sim);
}

// Rate dropout: after the fault the law is z = -R^T k R y (no velocity term) for each law.
TEST(VaneFaults, RateDropoutLeavesTheProportionalLaw) {
  const sail::ModalModel model = sail::readModalModel(kModel);
  for (const sail::ControllerType type :
       {sail::ControllerType::Attitude, sail::ControllerType::Av1}) {
    sail::Simulation sim(config(sail::toString(type), "[{kind: rate_dropout, time_s: 20}]"), model,
                         type, kModel);
    run(sim);
    const sail::CollocatedController& c = *sim.getController();
    const sail::ControllerUpdate& u = c.getLastUpdate();
    const sail::ControlModel& m = c.getControlModel();
    const sail::Vector8d zP = -m.R.transpose() * (c.getOptions().gains.k * u.measurements.Ry);
    EXPECT_LT((u.zCommanded - zP).norm(), 1e-15 * (1 + zP.norm())) << sail::toString(type);
    EXPECT_EQ(u.measurements.Ry_dot.norm(), 0.0);
  }
}

// Attitude bias: R y is that of the attitude turned by the bias (rotation vector in B).
TEST(VaneFaults, AttitudeBiasShiftsTheMeasuredAttitude) {
  const sail::ModalModel model = sail::readModalModel(kModel);
  sail::Simulation sim(
      config("attitude", "[{kind: attitude_bias, time_s: 20, bias_deg: [0.5, 0, -0.3]}]"), model,
      sail::ControllerType::Attitude, kModel);
  run(sim);
  const sail::CollocatedController& c = *sim.getController();
  SimTK::State s = sim.getState();  // one more update by hand, on a copy of the State now
  c.update(s);
  const sail::ControllerUpdate& u = c.getLastUpdate();
  sim.getSystem().realize(sim.getState(), SimTK::Stage::Velocity);
  const sail::SailOutputs o = sim.getSail().calcOutputs(sim.getState());
  const Eigen::Vector3d b = Eigen::Vector3d(0.5, 0, -0.3) * sail::kDegToRad;
  const Eigen::Matrix3d Rb = Eigen::AngleAxisd(b.norm(), b.normalized()).toRotationMatrix();
  const Eigen::Matrix3d R_meas = sail::calcRotationFromQuaternion(o.q_IB) * Rb;
  const Eigen::Quaterniond q_meas(R_meas);
  const Eigen::Vector4d qm(q_meas.w(), q_meas.x(), q_meas.y(), q_meas.z());
  sail::SensorInput in;
  in.q_IB = qm;
  in.q_IB_desired = c.getOptions().q_IB_desired;
  in.w_IB_B = o.w_IB_B;
  in.v_IB_B = o.v_IB_B;
  in.eta = sim.getSail().getEta(sim.getState());
  in.etaDot = sim.getSail().getEtaDot(sim.getState());
  const sail::Measurements ref = sail::calcMeasurements(c.getControlModel(), in);
  ASSERT_DOUBLE_EQ(u.time, sim.time());
  EXPECT_LT((u.measurements.Ry - ref.Ry).norm(), 1e-12);
  in.q_IB = o.q_IB;  // and it is not the unbiased one (at a 90 deg error 2 eps is not linear
  // in the bias: the shift is cos(90 deg / 2) |b| or so, not |b|)
  const sail::Measurements truth = sail::calcMeasurements(c.getControlModel(), in);
  EXPECT_GT((u.measurements.Ry - truth.Ry).norm(), 0.5 * b.norm());
}
