#include "sail/scenarios/simulation.h"

#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "sail/common/errors.h"
#include "sail/controllers/fault_injector.h"
#include "sail/scenarios/heliocentric.h"
#include "sail/simbody_sail/sun_gravity.h"

namespace sail {
namespace {

// The controller, plus vane-rate statistics. The angle box has a seam: (+-pi/2, a2) and
// (-+pi/2, -a2) are the same vane plane (normal reversed), so an allocation that crosses it
// jumps by ~180 degrees in alpha1 while the double-sided vane hardly moves. The physical rate
// is therefore measured as the rotation of the vane's plane, acos(|n_k . n_k-1|)/dt; the raw
// parameter rate is kept as well.
// A vane whose force demand is missed by more than this fraction of its largest force 2 P A_v
// counts as saturated (ActuationUpdate::saturated).
constexpr double kSaturatedFraction = 0.01;

class RecordingController : public CollocatedController {
 public:
  RecordingController(const FlexibleSail& sail, const ControllerOptions& options,
                      VaneRateStats* stats)
      : CollocatedController(sail, options), sail_(sail), stats_(stats), dt_(1.0 / options.rate) {}
  void handleEvent(SimTK::State& state, SimTK::Real accuracy, bool& terminate) const override {
    if (restartPoint) restartPoint(state);  // before the update: a restart point
    const auto start = std::chrono::steady_clock::now();
    // The previous command is the State's vane angles (no memory in the handler).
    // The normals are the sail's (cached per angle change, which the next derivative
    // evaluations reuse): those of the previous command now, of the new one after the update.
    const std::array<Eigen::Vector3d, kNumVanes> prev = sail_.getVaneNormals_K(state);
    const VaneAngles prevAngles = sail_.getVaneAngles(state);
    CollocatedController::handleEvent(state, accuracy, terminate);
    const ControllerUpdate& u = getLastUpdate();
    if (stats_->updates > 0) {
      stats_->peakAngleRate = std::max(stats_->peakAngleRate, u.maxVaneRate);
      const std::array<Eigen::Vector3d, kNumVanes>& now = sail_.getVaneNormals_K(state);
      double worst = 0;
      for (int v = 0; v < kNumVanes; ++v) {
        const Eigen::Vector3d& n = now[v];
        const Eigen::Vector3d& n0 = prev[v];
        worst = std::max(worst, std::acos(std::min(1.0, std::abs(n.dot(n0)))) / dt_);
      }
      stats_->peakPlaneRate = std::max(stats_->peakPlaneRate, worst);
      stats_->sumPlaneRate += worst;
    }
    recordActuation(state, prevAngles, u);
    ++stats_->updates;
    stats_->controlWallTime +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

  std::function<void(const SimTK::State&)> restartPoint;  // checkpoint.h
  VaneActuatorOptions actuator;                           // enabled: second-order vanes

 private:
  // The cost accounting of this update (vane_actuation.h); with the actuator, the vanes hold
  // its mean angle over the coming period instead of the command.
  Eigen::Vector3d position_I(const SimTK::State& state) const {
    const SimTK::Vec3 p = sail_.getBody().getBodyOriginLocation(state);
    return {p[0], p[1], p[2]};
  }

  void recordActuation(SimTK::State& state, const VaneAngles& prev,
                       const ControllerUpdate& u) const {
    ActuationUpdate a;
    a.previous = prev;
    a.command = u.alpha;
    a.period = dt_;
    const double fMax = 2.0 * sail_.getOptions().sun.calcPressure(u.time, position_I(state)) *
                        sail_.getModel()->vane_area;
    const double slewStep = getOptions().allocation.slewRateLimit * dt_;
    for (int v = 0; v < 4; ++v) {
      const auto i = static_cast<std::size_t>(v);
      a.saturated[i] = fMax > 0 && u.residual.segment<2>(2 * v).norm() > kSaturatedFraction * fMax;
      const double step = (u.alpha - prev).segment<2>(2 * v).cwiseAbs().maxCoeff();
      a.rateLimited[i] = slewStep > 0 && step > 0 && step >= slewStep * (1 - 1e-9);
    }
    if (!actuator.enabled) {
      recordKinematicUpdate(stats_->actuation, a);
      return;
    }
    sail_.setVaneAngles(state, recordActuatedUpdate(stats_->actuation, a, actuator));
  }

  const FlexibleSail& sail_;
  VaneRateStats* stats_;  // owned by the Simulation
  double dt_;             // [s] update period
};

// Restart points of a run without a controller: a periodic event that changes nothing.
class RestartPointEvent : public SimTK::PeriodicEventHandler {
 public:
  RestartPointEvent(double period, std::function<void(const SimTK::State&)> f)
      : SimTK::PeriodicEventHandler(period), f_(std::move(f)) {}
  void handleEvent(SimTK::State& state, SimTK::Real, bool& terminate) const override {
    terminate = false;
    f_(state);
  }

 private:
  std::function<void(const SimTK::State&)> f_;
};

// Names the first non-finite state variable of \p s (q, u of the free body, eta, eta_dot).
std::string describeNonFinite(const SimTK::State& s, const FlexibleSail& sail) {
  static const char* qNames[7] = {"attitude quaternion q0",
                                  "attitude quaternion q1",
                                  "attitude quaternion q2",
                                  "attitude quaternion q3",
                                  "position x1",
                                  "position x2",
                                  "position x3"};
  static const char* uNames[6] = {"angular velocity w1", "angular velocity w2",
                                  "angular velocity w3", "velocity v1",
                                  "velocity v2",         "velocity v3"};
  const SimTK::Vector& q = s.getQ();
  const SimTK::Vector& u = s.getU();
  for (int i = 0; i < q.size(); ++i)
    if (!std::isfinite(q[i]))
      return i < 7 ? qNames[i] : "generalized coordinate " + std::to_string(i);
  for (int i = 0; i < u.size(); ++i)
    if (!std::isfinite(u[i])) return i < 6 ? uNames[i] : "generalized speed " + std::to_string(i);
  const Eigen::VectorXd eta = sail.getEta(s), etaDot = sail.getEtaDot(s);
  for (int k = 0; k < eta.size(); ++k)
    if (!std::isfinite(eta[k])) return "modal coordinate eta_" + std::to_string(k + 1);
  for (int k = 0; k < etaDot.size(); ++k)
    if (!std::isfinite(etaDot[k])) return "modal rate eta_dot_" + std::to_string(k + 1);
  return "an auxiliary state variable";
}

// A force element that applies no force: evaluated at every derivative evaluation of the
// integrator, it is the place where an interrupt request and non-finite state are noticed
// whatever the integrator is doing (however small its steps).
class RunWatch : public SimTK::Force::Custom::Implementation {
 public:
  explicit RunWatch(const FlexibleSail& sail) : sail_(sail) {}
  void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>&,
                 SimTK::Vector_<SimTK::Vec3>&, SimTK::Vector&) const override {
    const double t = s.getTime();
    // Not while the integrator initialises (it cannot be interrupted there; advanceTo is).
    if (armed && checkInterrupt(t)) throw RunInterrupted(t);
    // The caller's stop poll (setStopPoll), every pollEvery-th evaluation inside advanceTo;
    // once it asked to stop, every evaluation throws (Simbody retries a failed step with
    // smaller ones).
    if (polling && (stopRequested || (poll && ++sincePoll >= pollEvery && pollNow()))) {
      stopRequested = true;
      throw RunInterrupted(t);
    }
    const SimTK::Vector& y = s.getY();
    // One pass over the contiguous data (element access through SimTK::Vector is a virtual
    // call per entry, at every derivative evaluation).
    const int n = y.size();
    const double* data = n > 0 && y.hasContiguousData() ? y.getContiguousScalarData() : nullptr;
    // A finite sum means every entry is finite (an inf or NaN makes the sum inf or NaN); a
    // non-finite sum of finite entries (overflow) falls through to the loop, which finds none.
    if (data && std::isfinite(Eigen::Map<const Eigen::VectorXd>(data, n).sum())) return;
    for (int i = 0; i < n; ++i) {
      if (std::isfinite(y[i])) continue;
      std::ostringstream m;
      m << "the state became non-finite at t = " << t << " s: " << describeNonFinite(s, sail_)
        << " is " << y[i] << " (the model or the step is unstable; see docs/reliability.md)";
      failure = m.str();
      throw NumericalFailure(m.str());
    }
  }
  SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0; }

  /// The last non-finite state seen (Simbody retries a failed step with smaller ones first).
  mutable std::string failure;
  bool armed = false;          ///< interrupts are noticed (after the integrator's initialisation)
  std::function<bool()> poll;  ///< Simulation::setStopPoll
  int pollEvery = 1;
  mutable int sincePoll = 0;
  mutable bool stopRequested = false;  ///< the poll asked to stop (in this advanceTo)
  bool polling = false;  ///< inside advanceTo (not while the State is modified from outside)

 private:
  bool pollNow() const {
    sincePoll = 0;
    return poll();
  }
  const FlexibleSail& sail_;
};

FlexibleSailOptions sailOptions(const ScenarioConfig& c, const RunController& controller) {
  FlexibleSailOptions opt;
  opt.numModes = c.modes;
  opt.sun.pressure = c.pressure;
  opt.sun.s_I = c.sunDirection_I;
  opt.sun.sunAtOrigin = c.orbit.enabled;  // heliocentric: Sun vector and 1/r^2 from the position
  opt.membraneSrp = c.membraneSrp;
  opt.vaneForces = controller.has_value() || c.pressure > 0;
  opt.paperLinear = c.paperLinear;
  opt.decorationScale = c.deflectionScale;
  opt.cmOffset_B = Eigen::Vector3d(c.cmOffset.inPlane_B[0], c.cmOffset.inPlane_B[1], 0.0);
  opt.cpNormalOffset = c.cmOffset.billow;
  return opt;
}

ControllerOptions controllerOptions(const ScenarioConfig& c, ControllerType controller,
                                    const Gains& gains, const Eigen::Vector4d& q_d) {
  ControllerOptions co;
  co.type = controller;
  co.gains = gains;
  co.rate = c.controlRateHz;
  co.q_IB_desired = q_d;
  co.allocation.w1 = c.w1;
  co.allocation.w2 = c.w2;
  co.allocation.slewRateLimit = c.slewRateLimit;
  co.allocation.lagTimeConstant = c.lagTimeConstant;
  co.exactTrajectoryVelocity = !c.estimator;
  co.estimator.cutoffFrequency = c.estimatorCutoffHz;
  co.noise = c.sensors;
  co.faults = c.faults;  // the sensor faults; vane faults come through the State
  return co;
}

const ModalModel& checkedModel(const ScenarioConfig& c, const ModalModel& model,
                               const std::string& modelName) {
  if (c.modes > model.numModes())
    throw sail::InputError(c.sourceFile + ": key 'model.modes': value " + std::to_string(c.modes) +
                           " exceeds the " + std::to_string(model.numModes()) + " modes in " +
                           modelName);
  return model;
}

}  // namespace

SimTK::Integrator* makeIntegrator(IntegratorType type, const SimTK::MultibodySystem& system) {
  switch (type) {
    case IntegratorType::RkMerson:
      return new SimTK::RungeKuttaMersonIntegrator(system);
    case IntegratorType::Rk3:
      return new SimTK::RungeKutta3Integrator(system);
    case IntegratorType::RkFeldberg:
      return new SimTK::RungeKuttaFeldbergIntegrator(system);
    case IntegratorType::Cpodes:
      return new SimTK::CPodesIntegrator(system);
    case IntegratorType::Verlet:
      return new SimTK::VerletIntegrator(system);
  }
  throw std::logic_error("makeIntegrator: unknown IntegratorType");
}

class Simulation::Impl {
 public:
  Impl(const ScenarioConfig& c, const ModalModel& model, const RunController& controller,
       const std::string& modelName)
      : config(c),
        controller(controller),
        controllerName(toString(controller)),
        matter(system),
        forces(system),
        body(FlexibleSail::makeSailBody(matter.Ground(), checkedModel(c, model, modelName))),
        sail(forces, body, model, sailOptions(c, controller)),
        q_d(calcQuaternionFromEuler123(c.targetEuler)) {
    gains.k = c.k;
    gains.kPrime = c.kPrime;
    gains.kV = c.kV;
    kV = gains.effectiveKv(model->boom_length);
    auto* w = new RunWatch(sail);
    watch = w;
    SimTK::Force::Custom(forces, w);
    // Vane faults act on the physical vanes, with or without a controller (fault_injector.h).
    bool vaneFaults = false;
    for (const FaultSpec& f : c.faults) vaneFaults = vaneFaults || isVaneFault(f.kind);
    if (vaneFaults) system.addEventHandler(new FaultInjector(sail, c.faults));
    if (c.orbit.enabled) SimTK::Force::Custom(forces, new SunGravity(body, c.orbit.mu));
    if (c.steering.enabled) {  // before the controller: at a common time the command goes first
      steering = new SteeringCommand(forces, body, c.steering);
      system.addEventHandler(steering);
    }
    if (controller) {
      ControllerOptions co = controllerOptions(c, *controller, gains, q_d);
      if (steering) {
        const SteeringCommand* st = steering;
        co.desiredAttitude = [st](const SimTK::State& s) { return st->getTarget(s); };
      }
      auto* handler = new RecordingController(sail, co, &stats);
      if (c.actuator.enabled) c.actuator.validate();
      handler->actuator = c.actuator;
      ctrl = handler;
      system.addEventHandler(handler);
    }
  }

  void initialize() {
    SimTK::State s = system.realizeTopology();
    const ScenarioConfig& c = config;
    const SimTK::Rotation R_IB(SimTK::BodyRotationSequence, c.initialEuler[0], SimTK::XAxis,
                               c.initialEuler[1], SimTK::YAxis, c.initialEuler[2], SimTK::ZAxis);
    body.setQToFitRotation(s, R_IB);
    if (c.orbit.enabled) {
      body.setQToFitTranslation(s, SimTK::Vec3(c.orbit.r_I[0], c.orbit.r_I[1], c.orbit.r_I[2]));
      body.setUToFitLinearVelocity(s, SimTK::Vec3(c.orbit.v_I[0], c.orbit.v_I[1], c.orbit.v_I[2]));
    }
    if (steering) {  // the command at t = 0; the sail starts on it unless initial_euler_deg
      steering->update(s);
      if (c.steering.startOnCommand) {
        const Eigen::Vector4d q = steering->getTarget(s);
        body.setQToFitRotation(s, SimTK::Rotation(SimTK::Quaternion(q[0], q[1], q[2], q[3])));
      }
    }
    body.setUToFitAngularVelocity(
        s, R_IB * SimTK::Vec3(c.initialRate_B[0], c.initialRate_B[1], c.initialRate_B[2]));
    if (c.initialModalRate != 0.0 && c.modes > 0)
      sail.setEtaDot(s, Eigen::VectorXd::Constant(c.modes, c.initialModalRate));
    if (modifier) modifier(s);
    integ.reset(makeIntegrator(integratorType(), system));
    integ->setAccuracy(c.accuracy);
    stepper = std::make_unique<SimTK::TimeStepper>(system, *integ);
    stepper->initialize(s);  // the reporters and the controller also fire at t = 0
    watch->armed = true;
  }

  void initializeFrom(const std::function<void(SimTK::State&)>& restore, double stepSize,
                      const VaneRateStats& saved) {
    SimTK::State s = system.realizeTopology();
    restore(s);
    stats = saved;
    watch->armed = false;
    integ.reset(makeIntegrator(integratorType(), system));
    integ->setAccuracy(config.accuracy);
    // The step the original integrator would have tried next: an explicit Runge-Kutta
    // integrator carries nothing else from one step to the next (docs/checkpoints.md).
    integ->setInitialStepSize(stepSize);
    stepper = std::make_unique<SimTK::TimeStepper>(system, *integ);
    stepper->initialize(s);
    // Integrator::initialize() always projects (ProjectOptions::ForceProjection): it
    // renormalises the attitude quaternion, which the original run, whose quaternion was
    // within the constraint tolerance, did not do at this time. Put the saved bits back.
    SimTK::State& a = integ->updAdvancedState();
    bool same = true;
    for (int i = 0; i < s.getNQ() && same; ++i) same = a.getQ()[i] == s.getQ()[i];
    for (int i = 0; i < s.getNU() && same; ++i) same = a.getU()[i] == s.getU()[i];
    if (!same) {
      a.updQ() = s.getQ();
      a.updU() = s.getU();
      system.realize(a, SimTK::Stage::Acceleration);
      integ->reinitialize(SimTK::Stage::Position, false);
    }
    watch->armed = true;
  }

  // A run is controlled when the integrator stops at every update: the built-in controller, an
  // external one (addController, e.g. a Python controller) or an event handler the caller added.
  IntegratorType integratorType() const {
    return runIntegrator(config, controller.has_value() || addedHandlers > 0);
  }

  ScenarioConfig config;
  RunController controller;
  int addedHandlers = 0;  // event handlers added through Simulation::addEventHandler
  std::string controllerName;
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter;
  SimTK::GeneralForceSubsystem forces;
  SimTK::MobilizedBody::Free body;
  FlexibleSail sail;
  Eigen::Vector4d q_d;
  Gains gains;
  double kV = 0;
  VaneRateStats stats;
  RecordingController* ctrl = nullptr;     // owned by system
  SteeringCommand* steering = nullptr;     // owned by system (steering.*)
  ExternalController* external = nullptr;  // owned by system (addController)
  RunWatch* watch = nullptr;               // owned by the force subsystem
  std::function<void(SimTK::State&)> modifier;
  std::unique_ptr<SimTK::Integrator> integ;
  std::unique_ptr<SimTK::TimeStepper> stepper;
  bool needsRestart = false;  // the last advanceTo was interrupted inside a step
};

Simulation::Simulation(const ScenarioConfig& config, const ModalModel& model,
                       const RunController& controller, const std::string& modelName)
    : impl_(std::make_unique<Impl>(config, model, controller, modelName)) {}
Simulation::Simulation(const ScenarioConfig& config, const ModalModel& model,
                       const std::string& controller, const std::string& modelName)
    : Simulation(config, model, parseRunController(controller), modelName) {}

Simulation::~Simulation() = default;

void Simulation::addEventReporter(SimTK::ScheduledEventReporter* reporter) {
  if (isInitialized()) throw std::logic_error("Simulation::addEventReporter after initialize()");
  impl_->system.addEventReporter(reporter);
}

void Simulation::addEventReporter(SimTK::TriggeredEventReporter* reporter) {
  if (isInitialized()) throw std::logic_error("Simulation::addEventReporter after initialize()");
  impl_->system.addEventReporter(reporter);
}

void Simulation::addEventHandler(SimTK::ScheduledEventHandler* handler) {
  if (isInitialized()) throw std::logic_error("Simulation::addEventHandler after initialize()");
  impl_->system.addEventHandler(handler);
  ++impl_->addedHandlers;
}

void Simulation::addEventHandler(SimTK::TriggeredEventHandler* handler) {
  if (isInitialized()) throw std::logic_error("Simulation::addEventHandler after initialize()");
  impl_->system.addEventHandler(handler);
  ++impl_->addedHandlers;
}

void Simulation::addController(ExternalController* controller) {
  std::unique_ptr<ExternalController> owned(controller);  // deleted if refused
  if (isInitialized()) throw std::logic_error("Simulation::addController after initialize()");
  if (impl_->ctrl || impl_->external)
    throw std::logic_error("Simulation::addController: the simulation has a controller already (" +
                           (impl_->ctrl ? impl_->controllerName : std::string("an external one")) +
                           ")");
  impl_->system.addEventHandler(owned.release());
  impl_->external = controller;
  ++impl_->addedHandlers;  // a controlled run for the default integrator (runIntegrator)
}

void Simulation::setInitialStateModifier(std::function<void(SimTK::State&)> f) {
  impl_->modifier = std::move(f);
}

void Simulation::setRestartPointListener(std::function<void(const SimTK::State&)> f,
                                         double nonePeriod) {
  if (isInitialized())
    throw std::logic_error("Simulation::setRestartPointListener after initialize()");
  if (impl_->ctrl) {
    impl_->ctrl->restartPoint = std::move(f);
  } else if (impl_->external) {
    impl_->external->restartPoint = std::move(f);
  } else {
    if (!(nonePeriod > 0)) throw sail::InputError("Simulation: restart-point period must be > 0");
    impl_->system.addEventHandler(new RestartPointEvent(nonePeriod, std::move(f)));
  }
}

void Simulation::initializeFrom(const std::function<void(SimTK::State&)>& restore, double stepSize,
                                const VaneRateStats& stats) {
  if (isInitialized()) throw std::logic_error("Simulation::initializeFrom after initialize()");
  impl_->initializeFrom(restore, stepSize, stats);
}

void Simulation::initialize() {
  if (isInitialized()) throw std::logic_error("Simulation::initialize called twice");
  impl_->initialize();
}

bool Simulation::isInitialized() const { return impl_->stepper != nullptr; }

void Simulation::setStopPoll(std::function<bool()> poll, int everyEvaluations) {
  if (everyEvaluations < 1)
    throw sail::InputError("Simulation::setStopPoll: everyEvaluations = " +
                           std::to_string(everyEvaluations) + " must be >= 1");
  impl_->watch->poll = std::move(poll);
  impl_->watch->pollEvery = everyEvaluations;
  impl_->watch->sincePoll = 0;
}

RunStatus Simulation::advanceTo(double t) {
  if (!isInitialized()) throw std::logic_error("Simulation::advanceTo before initialize()");
  if (!std::isfinite(t))
    throw sail::InputError("Simulation::advanceTo: t = " + sail::formatNumber(t) +
                           " s is not a finite time");
  if (checkInterrupt(time())) return RunStatus::Interrupted;
  RunWatch& watch = *impl_->watch;
  watch.stopRequested = false;
  watch.polling = true;
  struct PollingOff {
    RunWatch& w;
    ~PollingOff() {
      w.polling = false;
      w.stopRequested = false;
    }
  } pollingOff{watch};
  try {
    if (impl_->needsRestart) {
      // The integrator gave up inside the interrupted step; restart it from the last State it
      // reached (events due at exactly that time, e.g. a controller update, fire again).
      const SimTK::State s = impl_->integ->getState();
      impl_->needsRestart = false;
      impl_->stepper->initialize(s);
    }
    impl_->stepper->stepTo(t);
  } catch (const std::exception&) {
    // Simbody treats an exception inside a step as a failed step: it retries with smaller
    // steps (each attempt throws at once) and then reports the step failure. An interrupt
    // (or the stop poll) wins; the State stays the last one the integrator reached, and the
    // integrator is re-armed so that the run can go on after clearInterrupt().
    if (!interruptRequested() && !watch.stopRequested) {
      // The integrator gave up because the state was non-finite: say so plainly.
      if (!impl_->watch->failure.empty()) throw NumericalFailure(impl_->watch->failure);
      throw;
    }
    impl_->needsRestart = true;
    return RunStatus::Interrupted;
  }
  return checkInterrupt(time()) && time() < t ? RunStatus::Interrupted : RunStatus::Completed;
}

double Simulation::time() const {
  if (!isInitialized()) return 0.0;
  return impl_->integ->getTime();
}

const SimTK::State& Simulation::getState() const {
  if (!isInitialized()) throw std::logic_error("Simulation::getState before initialize()");
  return impl_->integ->getState();
}

void Simulation::modifyState(const std::function<void(SimTK::State&)>& f) {
  if (!isInitialized()) throw std::logic_error("Simulation::modifyState before initialize()");
  SimTK::State& s = impl_->integ->updAdvancedState();
  const double t = s.getTime();
  f(s);
  if (s.getTime() != t) throw std::logic_error("Simulation::modifyState must not change the time");
  impl_->integ->reinitialize(SimTK::Stage::Instance, false);
}

const ScenarioConfig& Simulation::getConfig() const { return impl_->config; }
const std::string& Simulation::getControllerName() const { return impl_->controllerName; }
const RunController& Simulation::getRunController() const { return impl_->controller; }
const SimTK::MultibodySystem& Simulation::getSystem() const { return impl_->system; }
SimTK::MultibodySystem& Simulation::updSystem() { return impl_->system; }
const FlexibleSail& Simulation::getSail() const { return impl_->sail; }
const SimTK::MobilizedBody::Free& Simulation::getBody() const { return impl_->body; }
const CollocatedController* Simulation::getController() const { return impl_->ctrl; }
const VaneRateStats& Simulation::getVaneRateStats() const { return impl_->stats; }
const SimTK::Integrator& Simulation::getIntegrator() const {
  if (!isInitialized()) throw std::logic_error("Simulation::getIntegrator before initialize()");
  return *impl_->integ;
}
SimTK::Integrator& Simulation::updIntegrator() {
  if (!isInitialized()) throw std::logic_error("Simulation::updIntegrator before initialize()");
  return *impl_->integ;
}
const Eigen::Vector4d& Simulation::getTargetQuaternion() const { return impl_->q_d; }

Eigen::Vector4d Simulation::getTargetQuaternion(const SimTK::State& s) const {
  return impl_->steering ? impl_->steering->getTarget(s) : impl_->q_d;
}
double Simulation::getEffectiveKv() const { return impl_->kV; }
IntegratorType Simulation::getIntegratorType() const { return impl_->integratorType(); }

bool Simulation::isUnforced() const { return !impl_->controller && impl_->config.pressure == 0.0; }

}  // namespace sail
