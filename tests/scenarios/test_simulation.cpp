// sail::Simulation on the real paper sail (30-mode model of the scenarios.export_model
// fixture): stepping conserves energy when nothing drives the sail, modifyState reaches the
// dynamics, and an interrupt requested at a simulated time stops advanceTo inside one call.
#include "sail/modal_model/modal_model.h"
#include "sail/scenarios/scenario_config.h"
#include "sail/scenarios/simulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace {

const std::string kModel = std::string(SAIL_BINARY_DIR) + "/tests/scenario_paper_30.h5";

sail::ScenarioConfig config(const std::string& extra) {
  return sail::parseScenario("name: sim\nmodel: {file: " + kModel + ", modes: 8}\n" + extra,
                             "sim.yaml", ".");
}

}  // namespace

// Invariant: with no controller and no Sun pressure the total energy is conserved (to the
// integrator accuracy 1e-9 over 20 s: relative drift < 1e-6).
TEST(Simulation, UnforcedRunConservesEnergy) {
  const auto c = config("controllers: [none]\nsun: {pressure_Pa: 0}\n"
                        "dynamics: {initial_modal_rate: 0.01}\n"
                        "attitude: {initial_rate_deg_s: [0.01, -0.02, 0.005]}\n"
                        "simulation: {accuracy: 1.0e-9}\n");
  const sail::ModalModel model = sail::readModalModel(kModel);
  sail::Simulation sim(c, model, "none", kModel);
  EXPECT_TRUE(sim.isUnforced());
  EXPECT_EQ(sim.getController(), nullptr);
  sim.initialize();
  sim.getSystem().realize(sim.getState(), SimTK::Stage::Velocity);
  const double e0 = sim.getSail().calcTotalEnergy(sim.getState());
  ASSERT_GT(e0, 0.0);
  for (double t = 2; t <= 20; t += 2) ASSERT_EQ(sim.advanceTo(t), sail::RunStatus::Completed);
  EXPECT_DOUBLE_EQ(sim.time(), 20.0);
  sim.getSystem().realize(sim.getState(), SimTK::Stage::Velocity);
  EXPECT_NEAR(sim.getSail().calcTotalEnergy(sim.getState()) / e0, 1.0, 1e-6);
}

// modifyState: vanes turned edge-on to the Sun at t = 1 s from Python-style external control
// change the force: the angular velocity it produces differs from the run with the vanes facing
// the Sun (which, symmetric, produces none about x1, x2).
TEST(Simulation, ModifyStateReachesTheDynamics) {
  const auto c = config("controllers: [none]\nsimulation: {accuracy: 1.0e-9}\n");
  const sail::ModalModel model = sail::readModalModel(kModel);
  sail::Simulation sim(c, model, "none", kModel);
  sim.initialize();
  ASSERT_EQ(sim.advanceTo(1.0), sail::RunStatus::Completed);
  sail::VaneAngles alpha = sail::VaneAngles::Zero();
  alpha[0] = 0.5;  // vane 1 tilted about its first axis
  sim.modifyState([&](SimTK::State& s) { sim.getSail().setVaneAngles(s, alpha); });
  EXPECT_DOUBLE_EQ(sim.getSail().getVaneAngles(sim.getState())[0], 0.5);
  ASSERT_EQ(sim.advanceTo(5.0), sail::RunStatus::Completed);
  sim.getSystem().realize(sim.getState(), SimTK::Stage::Velocity);
  const auto w = sim.getSail().calcOutputs(sim.getState()).w_IB_B;
  EXPECT_GT(w.norm(), 1e-9);  // the tilted vane produces a torque
}

// An interrupt requested at t = 2.5 s stops one advanceTo(100) call there, inside the
// integrator loop (before the fix the request was only seen between chunks).
TEST(Simulation, InterruptAtSimulatedTimeStopsInsideOneCall) {
  const auto c = config("controllers: [av1]\n");
  const sail::ModalModel model = sail::readModalModel(kModel);
  sail::Simulation sim(c, model, "av1", kModel);
  sim.initialize();
  sail::clearInterrupt();
  sail::requestInterruptAt(2.5);
  EXPECT_EQ(sim.advanceTo(100.0), sail::RunStatus::Interrupted);
  EXPECT_GE(sim.time(), 2.0);
  EXPECT_LT(sim.time(), 3.0);
  sail::clearInterrupt();
  EXPECT_EQ(sim.advanceTo(4.0), sail::RunStatus::Completed);  // and it can go on
  EXPECT_DOUBLE_EQ(sim.time(), 4.0);
}
