#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <ctime>
#include <limits>
#include <stdexcept>
#include <string>

#include "sail/common/errors.h"
#include "sail/controllers/controllers.h"
#include "sail/simbody_sail/state_vector.h"

namespace sail {

void ControllerOptions::validate() const {
  gains.validate();
  if (!(rate > 0) || !std::isfinite(rate)) {
    throw sail::InputError("ControllerOptions: rate = " + sail::formatNumber(rate) +
                           " Hz, must be > 0");
  }
  for (const FaultSpec& f : faults)
    if (!isVaneFault(f.kind)) validateFaults({f}, HUGE_VAL, "ControllerOptions:");
  const double n = q_IB_desired.norm();
  if (!(n > 0) || !std::isfinite(n))
    throw sail::InputError("ControllerOptions: q_IB_desired must be a nonzero finite quaternion");
  if (!(estimator.cutoffFrequency > 0) || !std::isfinite(estimator.cutoffFrequency)) {
    throw sail::InputError("ControllerOptions: estimator.cutoffFrequency = " +
                           sail::formatNumber(estimator.cutoffFrequency) + " Hz, must be > 0");
  }
}

namespace {

VaneAllocationOptions allocationFor(const FlexibleSail& sail, VaneAllocationOptions o) {
  const double P = sail.getOptions().sun.pressure;
  if (P > 0) o.pressure = P;
  if (sail.getModel()->vane_area > 0) o.vaneArea = sail.getModel()->vane_area;
  return o;
}

ControllerOptions checked(const ControllerOptions& o) {
  o.validate();
  return o;
}

}  // namespace

// ---- the State element holding the controller's memory ------------------------------------

/// Allocates the memory discrete variable (Simbody's pattern for custom elements: indices set in
/// realizeTopology). It applies no force. The variable invalidates only Stage::Report: nothing
/// in the dynamics reads it, so changing it costs the integrator nothing.
class CollocatedController::MemoryElement final : public StateVectorElement {
 public:
  using StateVectorElement::StateVectorElement;
};

namespace {

using L = ControllerMemoryLayout;

void storeGenerator(const NoiseGeneratorState& g, double* out) {
  for (int w = 0; w < 4; ++w) {
    out[2 * w] = static_cast<double>(g[static_cast<std::size_t>(w)] & 0xffffffffull);
    out[2 * w + 1] = static_cast<double>(g[static_cast<std::size_t>(w)] >> 32);
  }
}

NoiseGeneratorState loadGenerator(const double* in) {
  NoiseGeneratorState g{};
  for (int w = 0; w < 4; ++w)
    g[static_cast<std::size_t>(w)] =
        static_cast<std::uint64_t>(in[2 * w]) | (static_cast<std::uint64_t>(in[2 * w + 1]) << 32);
  return g;
}

// CPU time of the calling thread [s] (not wall time: the machine may be shared).
double threadCpuSeconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

Eigen::Vector3d load3(const SimTK::Vector& m, int at) { return {m[at], m[at + 1], m[at + 2]}; }
void store3(SimTK::Vector& m, int at, const Eigen::Vector3d& v) {
  for (int i = 0; i < 3; ++i) m[at + i] = v[i];
}

}  // namespace

// ---- handler ---------------------------------------------------------------------------------

/// Calculators (allocator with its NLopt objects, estimator and noise objects loaded from and
/// stored back to the State at every update) and reporting data. No memory across updates.
struct CollocatedController::Scratch {
  Scratch(const ControllerOptions& o, const FlexibleSail& sail, double mass)
      : allocator(allocationFor(sail, o.allocation)), estimator(mass, o.estimator), noise(o.noise) {
    last.time = std::numeric_limits<double>::quiet_NaN();
  }
  Allocator allocator;
  TrajectoryVelocityEstimator estimator;
  SensorNoise noise;
  SensorInput input;  // its eta, etaDot keep their size: no allocation per update
  ControllerUpdate last;
  std::vector<ControllerUpdate> log;
  long updates = 0;
  ControllerTimings timings;
};

namespace {

// The sail's force subsystem, to which the memory element is added. The sail handle is const
// because controllers only read it; the subsystem itself belongs to the caller's (non-const)
// System, which must still be under construction (as for addEventHandler).
SimTK::GeneralForceSubsystem& forceSubsystemOf(const FlexibleSail& sail) {
  return const_cast<SimTK::GeneralForceSubsystem&>(sail.getForceSubsystem());
}

}  // namespace

CollocatedController::CollocatedController(const FlexibleSail& sail,
                                           const ControllerOptions& options)
    : SimTK::PeriodicEventHandler(1.0 / checked(options).rate),
      sail_(sail),
      options_(options),
      model_(ControlModel::fromModalModel(sail.getModel())),
      scratch_(std::make_unique<Scratch>(options, sail, model_.mass)) {
  SimTK::GeneralForceSubsystem& forces = forceSubsystemOf(sail);
  // Before the first update: no last time, no updates, estimator and force zero, the noise
  // generator seeded.
  SimTK::Vector initial(L::kSize, 0.0);
  initial[L::kLastTime] = SimTK::NaN;
  storeGenerator(SensorNoise::seededState(options.noise.seed), &initial[L::kNoise]);
  auto* element = new MemoryElement(forces.getMySubsystemIndex(), initial);
  SimTK::Force::Custom(forces, element);  // the subsystem owns the element
  memory_ = element;
}

CollocatedController::~CollocatedController() = default;

const ControllerOptions& CollocatedController::getOptions() const { return options_; }
const ControlModel& CollocatedController::getControlModel() const { return model_; }
const ControllerUpdate& CollocatedController::getLastUpdate() const { return scratch_->last; }
const std::vector<ControllerUpdate>& CollocatedController::getLog() const { return scratch_->log; }
long CollocatedController::getNumUpdates() const { return scratch_->updates; }
const ControllerTimings& CollocatedController::getTimings() const { return scratch_->timings; }

SimTK::Vector CollocatedController::getMemory(const SimTK::State& state) const {
  return memory_->get(state);
}

void CollocatedController::setMemory(SimTK::State& state, const SimTK::Vector& memory) const {
  if (memory.size() != L::kSize)
    throw sail::InputError("CollocatedController::setMemory: " + std::to_string(memory.size()) +
                           " values, expected " + std::to_string(L::kSize));
  memory_->upd(state) = memory;
}

long CollocatedController::getNumUpdates(const SimTK::State& state) const {
  return static_cast<long>(memory_->get(state)[L::kUpdates]);
}

void CollocatedController::reset() const {
  scratch_ = std::make_unique<Scratch>(options_, sail_, model_.mass);
}

void CollocatedController::handleEvent(SimTK::State& state, SimTK::Real,
                                       bool& shouldTerminate) const {
  shouldTerminate = false;
  update(state);
}

namespace {

Eigen::Vector3d netVaneForce_B(const VaneForces& f_K) {
  Eigen::Vector3d F = Eigen::Vector3d::Zero();
  for (int i = 0; i < kNumVanes; ++i) F += calcR_BK(i + 1) * f_K.segment<3>(3 * i);
  return F;
}

// The helpers below are called once per update from CollocatedController::update (the hot path
// of every controlled run): inline, in this file, no allocation.

inline const SensorInput& sensorInputOf(const SailOutputs& o, const Eigen::Vector4d& q_IB_desired,
                                        const FlexibleSail& sail, const SimTK::State& state,
                                        SensorInput& in) {
  in.q_IB = o.q_IB;
  in.q_IB_desired = q_IB_desired;
  in.w_IB_B = o.w_IB_B;
  in.v_IB_B = o.v_IB_B;
  in.eta = sail.mapEta(state);  // same size after the first update: a copy, no allocation
  in.etaDot = sail.mapEtaDot(state);
  return in;
}

// Trajectory velocity for av2 by Eq. 36-38, with the vane force held over the last interval
// taken as the mean of its values at both ends (trapezoid, in I). The estimator's memory comes
// from the State.
inline Eigen::Vector3d estimateTrajectoryVelocity_B(TrajectoryVelocityEstimator& estimator,
                                                    const SimTK::Vector& mem, long updates,
                                                    double dt, const Eigen::Matrix3d& R_IB,
                                                    const Eigen::Vector3d& v_hub_B,
                                                    const VaneForces& vaneForces_K) {
  const Eigen::Vector3d v_hub_I = R_IB * v_hub_B;
  if (updates == 0) {
    estimator.reset(v_hub_I);
  } else {
    estimator.setMemory(load3(mem, L::kLowPass), load3(mem, L::kVaneIntegral));
    const Eigen::Vector3d F_now_I = R_IB * netVaneForce_B(vaneForces_K);
    estimator.update(dt, 0.5 * (F_now_I + load3(mem, L::kNetForce)), v_hub_I);
  }
  return R_IB.transpose() * estimator.getEstimate_I();
}

// Allocation at the current pressure P (> 0): the angles for demand z at pressure P are those
// for z P0/P at the nominal P0 the allocator was built with. Warm start: alphaPrev.
inline void allocateAtPressure(Allocator& allocator, double P, const Eigen::Vector3d& s_B,
                               const VaneAngles& alphaPrev, double dt, bool timed,
                               ControllerTimings& timings, const AllocationFaults* faults,
                               ControllerUpdate& u) {
  const double P0 = allocator.getOptions().pressure;
  const double scale = P0 / P;
  const double allocStart = timed ? threadCpuSeconds() : 0.0;
  const AllocationResult r = allocator.allocate(s_B, u.zCommanded * scale, alphaPrev, dt, faults);
  if (timed) timings.allocationSeconds += threadCpuSeconds() - allocStart;
  u.alpha = r.alpha;
  u.zAllocated = r.zAllocated / scale;
  u.zAchieved = r.zAchieved / scale;
  u.cost = r.cost / (scale * scale);
  u.fallbacks = r.fallbacks;
  u.closedFormVanes = r.closedFormVanes;
}

// The estimator's memory for its next interval, with the net vane force (in I) right after the
// update.
inline void storeEstimatorMemory(SimTK::Vector& next, const TrajectoryVelocityEstimator& estimator,
                                 const Eigen::Vector3d& s_B, const VaneAngles& alpha, double P,
                                 double vaneArea, const Eigen::Matrix3d& R_IB,
                                 const VaneHealthSet& health) {
  store3(next, L::kLowPass, estimator.getLowPass_I());
  store3(next, L::kVaneIntegral, estimator.getVaneIntegral_I());
  VaneForces fK = VaneForces::Zero();
  for (int i = 0; i < kNumVanes; ++i) {
    if (health[static_cast<size_t>(i)] == VaneHealth::Lost) continue;  // no force
    const Eigen::Vector3d s_K = calcR_BK(i + 1).transpose() * s_B;
    fK.segment<3>(3 * i) = calcIdealVaneForce_K(s_K, alpha[2 * i], alpha[2 * i + 1], P, vaneArea);
  }
  store3(next, L::kNetForce, R_IB * netVaneForce_B(fK));
}

}  // namespace

void CollocatedController::update(SimTK::State& state) const {
  Scratch& sc = *scratch_;
  // Timings only when asked for (SAIL_CONTROLLER_TIMINGS=1, e.g. bench_control_interval): the
  // thread CPU clock is a system call (1.9 us each on the project's machine, four per update).
  static const bool timed = [] {
    const char* v = std::getenv("SAIL_CONTROLLER_TIMINGS");
    return v && std::string(v) == "1";
  }();
  const double start = timed ? threadCpuSeconds() : 0.0;
  if (state.getSystemStage() < SimTK::Stage::Velocity)
    sail_.getBody().getMatterSubsystem().getSystem().realize(state, SimTK::Stage::Velocity);
  // The memory, by reference into the State's discrete variable (no copy); everything read from
  // it is read before the update writes to it below.
  const SimTK::Vector& mem = memory_->get(state);
  const double tLast = mem[L::kLastTime];
  const long updates = static_cast<long>(mem[L::kUpdates]);

  // The modal rows come from the sensors below; the vane forces (the loads, which the new
  // angles invalidate at once) only for av2's estimator.
  const bool estimating = options_.type == ControllerType::Av2 && !options_.exactTrajectoryVelocity;
  SailOutputs o = sail_.calcSensedOutputs(state);
  if (estimating) o.vaneForces_K = sail_.getVaneForces(state);
  const double t = state.getTime();
  const double dt = std::isnan(tLast) ? 0.0 : t - tLast;
  const Eigen::Matrix3d R_IB = calcRotationFromQuaternion(o.q_IB);

  ControllerUpdate u;
  u.time = t;
  u.measurements = calcMeasurements(
      model_,
      sensorInputOf(
          o, options_.desiredAttitude ? options_.desiredAttitude(state) : options_.q_IB_desired,
          sail_, state, sc.input));
  const bool noisy = options_.noise.enabled();
  if (noisy) {
    sc.noise.setGeneratorState(loadGenerator(&mem[L::kNoise]));
    sc.noise.apply(u.measurements);
  }

  // Trajectory velocity for av2: exact, or estimated.
  u.v_traj_B = o.v_IB_B;
  if (estimating)
    u.v_traj_B = estimateTrajectoryVelocity_B(sc.estimator, mem, updates, dt, R_IB,
                                              u.measurements.v_hub_B, o.vaneForces_K);

  // Sensor faults (faults.h) after the estimator, which reads the true hub velocity history.
  if (!options_.faults.empty())
    applySensorFaults(options_.faults, t, sc.input, u.measurements, u.v_traj_B);

  u.zCommanded = calcControlLaw(options_.type, model_, options_.gains, u.measurements, u.v_traj_B);

  const VaneAngles alphaPrev = sail_.getVaneAngles(state);
  // The vane faults, known from the State (assumed perfect fault detection and isolation).
  const VaneHealthSet health = sail_.getVaneHealth(state);
  AllocationFaults faults;
  const bool faulty = !allHealthy(health);
  if (faulty) {
    faults.health = health;
    faults.B_Theta = model_.B_Theta;
  }
  const double P = sail_.getOptions().sun.calcPressure(t, o.p_IB_I);
  if (P > 0)
    allocateAtPressure(sc.allocator, P, o.s_B, alphaPrev, dt, timed, sc.timings,
                       faulty ? &faults : nullptr, u);
  else
    u.alpha = alphaPrev;  // no light: the vanes can do nothing
  u.residual = u.zCommanded - u.zAchieved;
  u.maxVaneRate = dt > 0 ? (u.alpha - alphaPrev).cwiseAbs().maxCoeff() / dt : 0.0;

  sail_.setVaneAngles(state, u.alpha);
  sail_.setCommandedForces(state, u.zCommanded);

  // The memory for the next update.
  SimTK::Vector& next = memory_->upd(state);
  next[L::kLastTime] = t;
  next[L::kUpdates] = static_cast<double>(updates + 1);
  if (noisy) storeGenerator(sc.noise.getGeneratorState(), &next[L::kNoise]);
  if (estimating)
    storeEstimatorMemory(next, sc.estimator, o.s_B, u.alpha, P, sc.allocator.getOptions().vaneArea,
                         R_IB, health);

  sc.last = u;
  ++sc.updates;
  if (options_.keepLog) sc.log.push_back(u);
  if (timed) sc.timings.totalSeconds += threadCpuSeconds() - start;
}

}  // namespace sail
