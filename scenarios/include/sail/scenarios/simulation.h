#pragma once
/// \file simulation.h
/// One simulation of a scenario: the Simbody system of the flexible sail built from a
/// ScenarioConfig, a ModalModel and one controller, initialised to the scenario's initial
/// conditions and advanced in time. sail_run (scenario_runner.cpp) adds its outputs to it; the
/// Python bindings step it and read or change its State. See docs/simulation_api.md.
///
/// Life cycle:
///   Simulation sim(config, model, "av1");   // system built, not yet initialised
///   sim.addEventReporter(new MyReporter);   // optional: outputs (Simbody takes ownership)
///   sim.initialize();                       // initial State; reporters/controller fire at t0
///   while (sim.time() < T) sim.advanceTo(std::min(T, sim.time() + dt));
///
/// Interrupts (run_status.h) are noticed inside the integrator loop: a watch force checks the
/// request at every force evaluation and throws RunInterrupted, which advanceTo() turns into
/// RunStatus::Interrupted. The same watch stops the run with NumericalFailure when a state
/// variable becomes non-finite, naming the time and the quantity.

#include <Simbody.h>

#include <functional>
#include <memory>
#include <string>

#include "sail/controllers/control.h"
#include "sail/controllers/controllers.h"
#include "sail/controllers/vane_actuation.h"
#include "sail/modal_model/modal_model.h"
#include "sail/scenarios/run_status.h"
#include "sail/scenarios/scenario_config.h"
#include "sail/simbody_sail/flexible_sail.h"

namespace sail {

/// A state variable became NaN or infinite; what() names the time and the quantity.
class NumericalFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Vane motion statistics over every controller update (see RecordingController).
struct VaneRateStats {
  double peakAngleRate = 0;  ///< [rad/s] max |alpha_k - alpha_{k-1}| / dt (parameter rate)
  double peakPlaneRate = 0;  ///< [rad/s] max rotation rate of a vane's plane
  double sumPlaneRate = 0;   ///< [rad/s] sum over updates of the largest vane's plane rate
  long updates = 0;
  double controlWallTime = 0;  ///< [s] wall time spent in the controller's updates
  /// Travel, seam flips, limited times, work per vane and the vane actuator's state
  /// (vane_actuation.h; scenario key vane_actuator.enabled).
  ActuationRecord actuation;
};

/// A controller added to a Simulation from outside (e.g. one written in Python, added by
/// RunHooks::configure to a Simulation built with controller "none") that gives the run its
/// restart points (docs/checkpoints.md), as the built-in controllers do: its handleEvent calls
/// restartPoint(state), when set, before it changes anything. Its memory must live in the
/// State (discrete variables), so that a run can be resumed from a checkpoint.
class ExternalController : public SimTK::PeriodicEventHandler {
 public:
  using SimTK::PeriodicEventHandler::PeriodicEventHandler;
  /// Set by Simulation::setRestartPointListener; called with the State just before an update.
  std::function<void(const SimTK::State&)> restartPoint;
};

/// Creates the integrator named by \p type for \p system (caller owns it).
SimTK::Integrator* makeIntegrator(IntegratorType type, const SimTK::MultibodySystem& system);

class Simulation {
 public:
  /// Builds the system with \p controller's handler (std::nullopt: none). Throws
  /// sail::InputError if config.modes exceeds the model's modes (naming model.modes and
  /// \p modelName).
  Simulation(const ScenarioConfig& config, const ModalModel& model, const RunController& controller,
             const std::string& modelName = "the model");
  /// The same for a controller name ("attitude", "av1", "av2" or "none"), parsed with
  /// parseRunController (a bad name is a sail::InputError listing the valid ones).
  Simulation(const ScenarioConfig& config, const ModalModel& model, const std::string& controller,
             const std::string& modelName = "the model");
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  // --- before initialize() -------------------------------------------------------------
  /// Adds an output (Simbody takes ownership). Only before initialize().
  void addEventReporter(SimTK::ScheduledEventReporter* reporter);
  void addEventReporter(SimTK::TriggeredEventReporter* reporter);
  /// Adds an event handler (Simbody takes ownership). Only before initialize(). A handler makes
  /// the run a controlled one for the default integrator (runIntegrator).
  void addEventHandler(SimTK::ScheduledEventHandler* handler);
  void addEventHandler(SimTK::TriggeredEventHandler* handler);
  /// Adds \p controller (Simbody takes ownership) as the run's controller: with controller
  /// "none" it provides the restart points (setRestartPointListener). Only before
  /// initialize() and before setRestartPointListener(), at most one, and only to a Simulation
  /// built with controller "none" (std::logic_error otherwise; \p controller is then deleted).
  void addController(ExternalController* controller);
  /// Called by initialize() on the initial State after the scenario's initial conditions were
  /// set and before the integrator starts (e.g. to set other modal coordinates or angles).
  void setInitialStateModifier(std::function<void(SimTK::State&)> f);

  /// Restart points (checkpoint.h, docs/checkpoints.md): \p f is called with the State just
  /// before every controller update (the integrator reached the update time; the update is
  /// still to come), also of an ExternalController (addController). With controller "none"
  /// and no ExternalController a do-nothing periodic event every \p nonePeriod [s] provides
  /// them (it stops the integrator at those times, nothing else). Before
  /// initialize() only.
  void setRestartPointListener(std::function<void(const SimTK::State&)> f, double nonePeriod);

  /// Realizes the topology, applies the initial attitude, rate and modal rate of the scenario,
  /// creates the integrator and initialises the time stepper (the reporters and the controller
  /// fire at t = 0). Only once.
  void initialize();
  bool isInitialized() const;
  /// Instead of initialize(): continues from a restart point. \p restore writes the saved
  /// variables into the System's default State; the integrator starts with \p stepSize (the
  /// original integrator's predicted next step) and the vane-rate statistics with \p stats.
  /// The events due at the State's time fire first (the controller update there).
  void initializeFrom(const std::function<void(SimTK::State&)>& restore, double stepSize,
                      const VaneRateStats& stats);

  /// A stop request that is not a signal to this process, e.g. Python's Ctrl-C
  /// (PyErr_CheckSignals): \p poll is called from inside the integrator loop at every
  /// \p everyEvaluations-th derivative evaluation (whatever the step sizes) and returns true to
  /// stop. advanceTo() then returns RunStatus::Interrupted with the State the integrator last
  /// reached, and a later advanceTo() goes on from there. The poll reads nothing of the State
  /// and changes nothing: a run that is not stopped is the same with and without it. An empty
  /// \p poll removes it. Any time.
  void setStopPoll(std::function<bool()> poll, int everyEvaluations);

  // --- after initialize() --------------------------------------------------------------
  /// Advances to \p t [s] (>= time(), finite: a non-finite \p t is a sail::InputError). Returns
  /// Completed when \p t was reached, Interrupted when an interrupt was requested (the State is
  /// then the last one the integrator reached). Throws NumericalFailure for non-finite state and
  /// whatever the integrator or an output throws (e.g. a full disk).
  RunStatus advanceTo(double t);
  double time() const;                   ///< [s] current simulated time
  const SimTK::State& getState() const;  ///< the current State (realized to Velocity)
  /// Changes the current State (e.g. vane angles with controller "none") and tells the
  /// integrator so; \p f must not change the time or the topology.
  void modifyState(const std::function<void(SimTK::State&)>& f);

  // --- parts -----------------------------------------------------------------------------
  const ScenarioConfig& getConfig() const;
  const std::string& getControllerName() const;   ///< toString(getRunController())
  const RunController& getRunController() const;  ///< std::nullopt for no controller
  const SimTK::MultibodySystem& getSystem() const;
  SimTK::MultibodySystem& updSystem();
  const FlexibleSail& getSail() const;
  const SimTK::MobilizedBody::Free& getBody() const;
  /// The controller handler, or nullptr for "none".
  const CollocatedController* getController() const;
  const VaneRateStats& getVaneRateStats() const;   ///< filled by the controller's updates
  const SimTK::Integrator& getIntegrator() const;  ///< only after initialize()
  SimTK::Integrator& updIntegrator();
  /// The integrator initialize() creates: runIntegrator(config, controlled), controlled = a
  /// controller or an event handler added with addEventHandler (final once initialized).
  IntegratorType getIntegratorType() const;
  const Eigen::Vector4d& getTargetQuaternion() const;  ///< q_d (w, x, y, z) from the scenario
  /// The target in \p s: the steering law's current command on a heliocentric run with
  /// steering.*, else getTargetQuaternion().
  Eigen::Vector4d getTargetQuaternion(const SimTK::State& s) const;
  double getEffectiveKv() const;  ///< [N s/m] the tip-velocity gain the av laws use
  /// True when total energy should be conserved (no controller, no Sun pressure).
  bool isUnforced() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sail
