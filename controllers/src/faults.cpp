#include "sail/controllers/faults.h"

#include <cmath>
#include <sstream>

#include "sail/common/errors.h"

namespace sail {

const ChoiceTable<FaultKind>& faultKinds() {
  static const ChoiceTable<FaultKind> t{{FaultKind::Stuck, "stuck"},
                                        {FaultKind::StuckAt, "stuck_at"},
                                        {FaultKind::AxisStuck, "axis_stuck"},
                                        {FaultKind::Lost, "lost"},
                                        {FaultKind::RateDropout, "rate_dropout"},
                                        {FaultKind::AttitudeBias, "attitude_bias"}};
  return t;
}

bool isVaneFault(FaultKind kind) {
  return kind != FaultKind::RateDropout && kind != FaultKind::AttitudeBias;
}

VaneHealth healthOf(const FaultSpec& f) {
  switch (f.kind) {
    case FaultKind::Stuck:
    case FaultKind::StuckAt:
      return VaneHealth::Stuck;
    case FaultKind::AxisStuck:
      return f.axis == 1 ? VaneHealth::Axis1Stuck : VaneHealth::Axis2Stuck;
    case FaultKind::Lost:
      return VaneHealth::Lost;
    default:
      return VaneHealth::Healthy;
  }
}

namespace {

[[noreturn]] void faultError(const std::string& where, size_t i, const FaultSpec& f,
                             const std::string& what) {
  std::ostringstream m;
  m << where << " fault " << i << " (" << faultKinds().name(f.kind) << "): " << what;
  throw sail::InputError(m.str());
}

void validateOne(const FaultSpec& f, size_t i, double duration, const std::string& where) {
  const std::string kind = faultKinds().name(f.kind);
  if (isVaneFault(f.kind) && (f.vane < 1 || f.vane > kNumVanes))
    faultError(where, i, f,
               "vane = " + std::to_string(f.vane) + " is outside the valid range [1, 4]");
  if (!isVaneFault(f.kind) && f.vane != 0)
    faultError(where, i, f,
               "vane = " + std::to_string(f.vane) + ": a sensor fault names no vane (omit 'vane')");
  if (!(f.time >= 0 && f.time < duration))
    faultError(where, i, f,
               "time_s = " + formatNumber(f.time) + " s is outside the run: valid range [0, " +
                   formatNumber(duration) + ") s (simulation.duration_s)");
  if (f.kind == FaultKind::StuckAt)
    for (int k = 0; k < 2; ++k)
      if (!(std::abs(f.angles[k]) <= kPi / 2))
        faultError(where, i, f,
                   "angles_deg[" + std::to_string(k) +
                       "] = " + formatNumber(f.angles[k] * kRadToDeg) +
                       " deg is outside the vane's range [-90, 90] deg");
  if (f.kind == FaultKind::AxisStuck && f.axis != 1 && f.axis != 2)
    faultError(where, i, f,
               "axis = " + std::to_string(f.axis) + " is not 1 (alpha1) or 2 (alpha2)");
  if (f.kind == FaultKind::AttitudeBias && !(f.bias.allFinite() && f.bias.norm() <= kPi))
    faultError(where, i, f,
               "bias_deg has magnitude " + formatNumber(f.bias.norm() * kRadToDeg) +
                   " deg; valid: a finite rotation vector of at most 180 deg");
}

}  // namespace

void validateFaults(const std::vector<FaultSpec>& faults, double duration,
                    const std::string& where) {
  for (size_t i = 0; i < faults.size(); ++i) {
    const FaultSpec& f = faults[i];
    validateOne(f, i, duration, where);
    for (size_t j = 0; j < i; ++j) {
      const FaultSpec& g = faults[j];
      if (isVaneFault(f.kind) && isVaneFault(g.kind) && f.vane == g.vane)
        faultError(where, i, f,
                   "vane " + std::to_string(f.vane) + " has a fault already (fault " +
                       std::to_string(j) + ", " + faultKinds().name(g.kind) +
                       "); give at most one fault per vane");
      if (!isVaneFault(f.kind) && f.kind == g.kind)
        faultError(where, i, f,
                   "listed twice (fault " + std::to_string(j) + "); give each sensor fault once");
    }
  }
}

Eigen::Vector4d quaternionOfRotationVector(const Eigen::Vector3d& b) {
  const double angle = b.norm();
  if (angle == 0) return {1, 0, 0, 0};
  const Eigen::Vector3d axis = b / angle;
  const double h = 0.5 * angle;
  return {std::cos(h), std::sin(h) * axis[0], std::sin(h) * axis[1], std::sin(h) * axis[2]};
}

bool applySensorFaults(const std::vector<FaultSpec>& faults, double t, const SensorInput& in,
                       Measurements& m, Eigen::Vector3d& v_traj_B) {
  bool active = false;
  for (const FaultSpec& f : faults) {
    if (isVaneFault(f.kind) || t < f.time) continue;
    active = true;
    if (f.kind == FaultKind::AttitudeBias) {
      // Only the rigid part 2 eps_e of R y changes: replace it by that of the biased attitude.
      const Eigen::Vector4d q_meas =
          multiplyQuaternions(in.q_IB, quaternionOfRotationVector(f.bias));
      const Eigen::Vector4d qe = calcErrorQuaternion(in.q_IB_desired, in.q_IB);
      const Eigen::Vector4d qeBiased = calcErrorQuaternion(in.q_IB_desired, q_meas);
      m.Ry += 2.0 * (qeBiased.tail<3>() - qe.tail<3>());
    } else {  // RateDropout: no velocity data; the laws keep their proportional part
      m.Ry_dot.setZero();
      m.y_dot.setZero();
      m.v_hub_B.setZero();
      v_traj_B.setZero();
    }
  }
  return active;
}

}  // namespace sail
