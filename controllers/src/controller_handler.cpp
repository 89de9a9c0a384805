#include <cmath>
#include <limits>
#include <stdexcept>

#include "sail/controllers.h"

namespace sail {

void ControllerOptions::validate() const {
  gains.validate();
  if (!(rate > 0) || !std::isfinite(rate)) {
    throw std::invalid_argument("ControllerOptions: rate = " + std::to_string(rate) +
                                " Hz, must be > 0");
  }
  const double n = q_IB_desired.norm();
  if (!(n > 0) || !std::isfinite(n))
    throw std::invalid_argument(
        "ControllerOptions: q_IB_desired must be a nonzero finite quaternion");
  if (!(estimator.cutoffFrequency > 0) || !std::isfinite(estimator.cutoffFrequency)) {
    throw std::invalid_argument("ControllerOptions: estimator.cutoffFrequency = " +
                                std::to_string(estimator.cutoffFrequency) + " Hz, must be > 0");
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

struct CollocatedController::Scratch {
  Scratch(const ControllerOptions& o, const FlexibleSail& sail, double mass)
      : allocator(allocationFor(sail, o.allocation)), estimator(mass, o.estimator), noise(o.noise) {
    last.time = std::numeric_limits<double>::quiet_NaN();
  }
  Allocator allocator;
  TrajectoryVelocityEstimator estimator;
  SensorNoise noise;
  ControllerUpdate last;
  std::vector<ControllerUpdate> log;
  long updates = 0;
  Eigen::Vector3d netVaneForceAfter_I = Eigen::Vector3d::Zero();  // at the last update
};

CollocatedController::CollocatedController(const FlexibleSail& sail,
                                           const ControllerOptions& options)
    : SimTK::PeriodicEventHandler(1.0 / checked(options).rate),
      sail_(sail),
      options_(options),
      model_(ControlModel::fromModalModel(sail.getModel())),
      scratch_(std::make_unique<Scratch>(options, sail, model_.mass)) {}

CollocatedController::~CollocatedController() = default;

const ControllerOptions& CollocatedController::getOptions() const { return options_; }
const ControlModel& CollocatedController::getControlModel() const { return model_; }
const ControllerUpdate& CollocatedController::getLastUpdate() const { return scratch_->last; }
const std::vector<ControllerUpdate>& CollocatedController::getLog() const { return scratch_->log; }
long CollocatedController::getNumUpdates() const { return scratch_->updates; }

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
  for (int i = 0; i < kNumVanes; ++i) F += calcR_BK_conventions(i + 1) * f_K.segment<3>(3 * i);
  return F;
}

}  // namespace

void CollocatedController::update(SimTK::State& state) const {
  Scratch& sc = *scratch_;
  if (state.getSystemStage() < SimTK::Stage::Velocity)
    sail_.getBody().getMatterSubsystem().getSystem().realize(state, SimTK::Stage::Velocity);
  const SailOutputs o = sail_.calcOutputs(state);
  const double t = state.getTime();
  const double dt = std::isnan(sc.last.time) ? 0.0 : t - sc.last.time;
  const Eigen::Matrix3d R_IB = calcRotationFromQuaternion(o.q_IB);

  SensorInput in;
  in.q_IB = o.q_IB;
  in.q_IB_desired = options_.q_IB_desired;
  in.w_IB_B = o.w_IB_B;
  in.v_IB_B = o.v_IB_B;
  in.eta = sail_.getEta(state);
  in.etaDot = sail_.getEtaDot(state);
  ControllerUpdate u;
  u.time = t;
  u.measurements = calcMeasurements(model_, in);
  sc.noise.apply(u.measurements);

  // Trajectory velocity for av2: exact, or Eq. 36-38 with the vane force held over the last
  // interval taken as the mean of its values at both ends (trapezoid, in I).
  u.v_traj_B = o.v_IB_B;
  if (options_.type == ControllerType::Av2 && !options_.exactTrajectoryVelocity) {
    const Eigen::Vector3d v_hub_I = R_IB * u.measurements.v_hub_B;
    if (sc.updates == 0) {
      sc.estimator.reset(v_hub_I);
    } else {
      const Eigen::Vector3d F_now_I = R_IB * netVaneForce_B(o.vaneForces_K);
      sc.estimator.update(dt, 0.5 * (F_now_I + sc.netVaneForceAfter_I), v_hub_I);
    }
    u.v_traj_B = R_IB.transpose() * sc.estimator.getEstimate_I();
  }

  u.zCommanded = calcControlLaw(options_.type, model_, options_.gains, u.measurements, u.v_traj_B);

  // Allocation at the current pressure: the angles for demand z at pressure P(t) are those
  // for z P0/P(t) at the nominal P0 the allocator was built with.
  const VaneAngles alphaPrev = sail_.getVaneAngles(state);
  const double P0 = sc.allocator.getOptions().pressure;
  const double P = sail_.getOptions().sun.calcPressure(t);
  if (P > 0) {
    const double scale = P0 / P;
    const AllocationResult r = sc.allocator.allocate(o.s_B, u.zCommanded * scale, alphaPrev, dt);
    u.alpha = r.alpha;
    u.zAchieved = r.zAchieved / scale;
    u.cost = r.cost / (scale * scale);
    u.fallbacks = r.fallbacks;
  } else {
    u.alpha = alphaPrev;  // no light: the vanes can do nothing
  }
  u.residual = u.zCommanded - u.zAchieved;
  u.maxVaneRate = dt > 0 ? (u.alpha - alphaPrev).cwiseAbs().maxCoeff() / dt : 0.0;

  sail_.setVaneAngles(state, u.alpha);
  sail_.setCommandedForces(state, u.zCommanded);

  // Net vane force right after the update, for the estimator's next interval.
  VaneForces fK = VaneForces::Zero();
  for (int i = 0; i < kNumVanes; ++i) {
    const Eigen::Vector3d s_K = calcR_BK_conventions(i + 1).transpose() * o.s_B;
    fK.segment<3>(3 * i) = calcIdealVaneForce_K(s_K, u.alpha[2 * i], u.alpha[2 * i + 1], P,
                                                sc.allocator.getOptions().vaneArea);
  }
  sc.netVaneForceAfter_I = R_IB * netVaneForce_B(fK);

  sc.last = u;
  ++sc.updates;
  if (options_.keepLog) sc.log.push_back(u);
}

}  // namespace sail
