#pragma once
/// \file faults.h
/// Actuator and sensor faults (issue 25 item 2; docs/controllers.md "Faults"): a tip vane stuck
/// (at its angles, or at given ones), one axis of a vane stuck, a vane lost, the rate sensors
/// dropping out, an attitude-sensor bias step, each from a time on. No Simbody: the physical
/// side is FlexibleSail's vane health (set by FaultInjector, fault_injector.h), the controller's
/// side the reallocation (vane_allocation.h) and applySensorFaults below.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "sail/common/choices.h"
#include "sail/controllers/control.h"
#include "sail/geometry/vane_health.h"

namespace sail {

/// The fault kinds, named as in a scenario's `faults:` list.
enum class FaultKind { Stuck, StuckAt, AxisStuck, Lost, RateDropout, AttitudeBias };
/// "stuck", "stuck_at", "axis_stuck", "lost", "rate_dropout", "attitude_bias".
const ChoiceTable<FaultKind>& faultKinds();
/// True for the four vane (actuator) faults, false for the two sensor faults.
bool isVaneFault(FaultKind kind);

/// One fault. Angles in radians (a scenario file holds degrees).
struct FaultSpec {
  FaultKind kind = FaultKind::Stuck;
  int vane = 0;     ///< 1..4 for a vane fault; 0 for a sensor fault
  double time = 0;  ///< [s] the fault acts from this time on
  /// [rad] stuck_at: (alpha1, alpha2) the vane is driven to at `time` and stays at.
  Eigen::Vector2d angles = Eigen::Vector2d::Zero();
  int axis = 0;  ///< axis_stuck: 1 (alpha1) or 2 (alpha2) frozen at its angle at `time`
  /// [rad] attitude_bias: rotation vector b in body (B) components; the attitude sensor reports
  /// q_IB (x) exp(b / 2), i.e. the body frame turned by |b| about b / |b|.
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();
};

/// The vane health a vane fault leaves (Stuck for stuck and stuck_at, Axis1/2Stuck, Lost);
/// Healthy for a sensor fault.
VaneHealth healthOf(const FaultSpec& fault);

/// Checks \p faults against a run of \p duration [s]: vane in 1..4 for vane faults (0 for sensor
/// faults), 0 <= time < duration, |angles| <= pi/2, axis 1 or 2, finite bias of at most pi, at
/// most one vane fault per vane and one fault of each sensor kind. Throws sail::InputError
/// "<where> fault <i> (kind): <key> = <value>: <why>" naming the valid range.
void validateFaults(const std::vector<FaultSpec>& faults, double duration,
                    const std::string& where = "faults");

/// The sensor faults active at time \p t applied to the measurements \p m computed from \p in: an
/// attitude bias recomputes R y with the biased attitude (the elastic part is unchanged); a rate
/// dropout zeroes every velocity measurement (R y', y', the hub velocity) and \p v_traj_B, so that
/// each law keeps only its proportional part z = -R^T k R y. True if a fault was active (the caller
/// then recomputes nothing else).
bool applySensorFaults(const std::vector<FaultSpec>& faults, double t, const SensorInput& in,
                       Measurements& m, Eigen::Vector3d& v_traj_B);

/// The quaternion (w, x, y, z) of the rotation vector \p b [rad].
Eigen::Vector4d quaternionOfRotationVector(const Eigen::Vector3d& b);

}  // namespace sail
