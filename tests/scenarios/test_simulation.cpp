// sail::Simulation on the real paper sail (30-mode model of the scenarios.export_model
// fixture): stepping conserves energy when nothing drives the sail, modifyState reaches the
// dynamics, and an interrupt requested at a simulated time, or a stop poll, stops advanceTo
// inside one call.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "sail/common/errors.h"
#include "sail/modal_model/modal_model.h"
#include "sail/scenarios/run_status.h"
#include "sail/scenarios/scenario_config.h"
#include "sail/scenarios/simulation.h"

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
  const auto c = config(
      "controllers: [none]\nsun: {pressure_Pa: 0}\n"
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

// setStopPoll (the Python module's Ctrl-C check, issue 27 item 13): the poll is asked inside
// one advanceTo(1e6) call, and when it says stop the call returns Interrupted at once; the
// simulation then goes on. A poll that never stops changes nothing: the same State bit for bit
// as a run without one. A non-finite end time is refused.
TEST(Simulation, StopPollStopsInsideOneCallAndChangesNothingOtherwise) {
  const auto c = config("controllers: [av1]\n");
  const sail::ModalModel model = sail::readModalModel(kModel);
  sail::clearInterrupt();

  sail::Simulation plain(c, model, "av1", kModel), polled(c, model, "av1", kModel);
  long calls = 0;
  polled.setStopPoll([&] { return ++calls < 0; }, 7);  // never stops
  plain.initialize();
  polled.initialize();
  ASSERT_EQ(plain.advanceTo(5.0), sail::RunStatus::Completed);
  ASSERT_EQ(polled.advanceTo(5.0), sail::RunStatus::Completed);
  EXPECT_GT(calls, 10);
  ASSERT_EQ(plain.getState().getNY(), polled.getState().getNY());
  for (int i = 0; i < plain.getState().getNY(); ++i)
    EXPECT_EQ(plain.getState().getY()[i], polled.getState().getY()[i]) << "y[" << i << "]";
  EXPECT_EQ(plain.getIntegrator().getNumStepsTaken(), polled.getIntegrator().getNumStepsTaken());

  // Stop at the 50th poll (every 10 evaluations): far before 1e6 s, inside the one call.
  sail::Simulation sim(c, model, "av1", kModel);
  sim.initialize();
  calls = 0;
  sim.setStopPoll([&] { return ++calls >= 50; }, 10);
  EXPECT_EQ(sim.advanceTo(1e6), sail::RunStatus::Interrupted);
  EXPECT_EQ(calls, 50);
  const double stopped = sim.time();
  EXPECT_GT(stopped, 0.0);
  EXPECT_LT(stopped, 100.0);  // 500 evaluations: a few tens of seconds of av1 at most
  sim.setStopPoll(nullptr, 1);
  EXPECT_EQ(sim.advanceTo(stopped + 1.0), sail::RunStatus::Completed);  // and it can go on
  EXPECT_DOUBLE_EQ(sim.time(), stopped + 1.0);

  for (const double t :
       {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
        std::numeric_limits<double>::quiet_NaN()})
    EXPECT_THROW(sim.advanceTo(t), sail::InputError) << t;
  EXPECT_DOUBLE_EQ(sim.time(), stopped + 1.0);
}

namespace {
// A 10 Hz handler that does nothing: the integrator stops at every update, as for a controller
// written outside the library (e.g. a Python callable).
class NoOpTick : public SimTK::PeriodicEventHandler {
 public:
  NoOpTick() : PeriodicEventHandler(0.1) {}
  void handleEvent(SimTK::State&, SimTK::Real, bool& terminate) const override {
    terminate = false;
  }
};
}  // namespace

// The default integrator (issue 28, docs/scenarios.md): rk3 when the run is controlled (a
// controller, or an event handler added to the Simulation) at >= 5 Hz, rk_merson otherwise; a
// given simulation.integrator is honoured either way. Checked on the integrator Simbody runs.
TEST(Simulation, ControlledRunsDefaultToRk3AndAGivenIntegratorIsHonoured) {
  const sail::ModalModel model = sail::readModalModel(kModel);
  auto method = [&](const std::string& extra, const std::string& controller, bool tick) {
    sail::Simulation sim(config(extra), model, controller, kModel);
    if (tick) sim.addEventHandler(new NoOpTick);
    sim.initialize();
    EXPECT_EQ(sim.getIntegrator().getMethodName(),
              sim.getIntegratorType() == sail::IntegratorType::Rk3
                  ? std::string("RungeKutta3")
                  : std::string("RungeKuttaMerson"));
    return sail::toString(sim.getIntegratorType());
  };
  EXPECT_EQ(method("", "av1", false), "rk3");
  EXPECT_EQ(method("", "attitude", false), "rk3");
  EXPECT_EQ(method("", "none", false), "rk_merson");
  EXPECT_EQ(method("", "none", true), "rk3");
  EXPECT_EQ(method("simulation: {integrator: rk_merson}\n", "av1", false), "rk_merson");
  EXPECT_EQ(method("simulation: {integrator: rk3}\n", "none", false), "rk3");
  EXPECT_EQ(method("control: {rate_hz: 1}\n", "av1", false), "rk_merson");  // below 5 Hz
}

// RK3 against RK-Merson on a controlled run (av1, 8 modes, 30 s = 300 intervals, accuracy
// 1e-6 for both): the two integrators' States agree to the accuracy asked for. Independent
// check of the default switch; the paper maneuver's metrics are compared by
// scripts/compare_integrators.sh (docs/paper_reproduction.md).
TEST(Simulation, Rk3AgreesWithRkMersonOnAControlledRun) {
  const sail::ModalModel model = sail::readModalModel(kModel);
  auto run = [&](const std::string& integrator) {
    sail::Simulation sim(config("simulation: {integrator: " + integrator + "}\n"), model, "av1",
                         kModel);
    sim.initialize();
    EXPECT_EQ(sim.advanceTo(30.0), sail::RunStatus::Completed);
    sim.getSystem().realize(sim.getState(), SimTK::Stage::Velocity);
    return sim.getSail().calcOutputs(sim.getState());
  };
  const auto a = run("rk3"), b = run("rk_merson");
  ASSERT_GT(b.w_IB_B.norm(), 1e-7);  // the maneuver has started: a non-trivial comparison
  EXPECT_LT((a.w_IB_B - b.w_IB_B).norm(), 1e-6 * b.w_IB_B.norm());
  ASSERT_GT(b.ud_b1_B.norm(), 1e-6);
  EXPECT_LT((a.ud_b1_B - b.ud_b1_B).norm(), 1e-4 * b.ud_b1_B.norm());
}

namespace {

// An external controller that only counts its updates and the restart points it reported.
class CountingController : public sail::ExternalController {
 public:
  CountingController(double period, std::vector<double>* updates)
      : sail::ExternalController(period), updates_(updates) {}
  void handleEvent(SimTK::State& s, SimTK::Real, bool& terminate) const override {
    terminate = false;
    if (restartPoint) restartPoint(s);
    updates_->push_back(s.getTime());
  }

 private:
  std::vector<double>* updates_;
};

}  // namespace

// addController: an ExternalController's updates are the restart points (no do-nothing event
// at the nonePeriod); refused once the simulation has a controller, or after initialize().
TEST(Simulation, ExternalControllerGivesTheRestartPoints) {
  const auto c = config("controllers: [none]\n");
  const sail::ModalModel model = sail::readModalModel(kModel);
  sail::Simulation sim(c, model, "none", kModel);
  std::vector<double> updates, restarts;
  sim.addController(new CountingController(0.25, &updates));
  sim.setRestartPointListener([&](const SimTK::State& s) { restarts.push_back(s.getTime()); },
                              0.4);  // would give 0, 0.4, 0.8 without the external controller
  EXPECT_THROW(sim.addController(new CountingController(0.1, &updates)), std::logic_error);
  sim.initialize();
  ASSERT_EQ(sim.advanceTo(1.1), sail::RunStatus::Completed);
  const std::vector<double> expected{0.0, 0.25, 0.5, 0.75, 1.0};
  EXPECT_EQ(updates, expected);
  EXPECT_EQ(restarts, expected);
  EXPECT_THROW(sim.addController(new CountingController(0.1, &updates)), std::logic_error);

  sail::Simulation builtin(config("controllers: [av1]\n"), model, "av1", kModel);
  EXPECT_THROW(builtin.addController(new CountingController(0.1, &updates)), std::logic_error);
}
