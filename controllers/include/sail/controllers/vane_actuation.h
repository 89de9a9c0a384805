#pragma once
/// \file vane_actuation.h
/// What moving the tip vanes costs (issue 25 item 3, docs/controllers.md "Actuation cost"): per
/// vane the angle travel (integral of |alpha_dot| over both gimbal axes), the seam flips, the
/// time spent slew-rate limited, force saturated or torque limited, and the actuator's work;
/// and the optional second-order vane actuator (a geared servo with inertia, damping and a
/// motor torque limit) that replaces the kinematic vanes (docs/theory.md section 7 "Vane
/// actuator"). No Simbody dependency: the scenario runner calls it once per control update.

#include <Eigen/Core>
#include <array>

namespace sail {

/// Eight vane angles [rad]: (alpha1, alpha2) of vane 1, ..., vane 4 (as VaneAngles).
using VaneAngleVector = Eigen::Matrix<double, 8, 1>;

/// The second-order vane actuator of each gimbal axis (all quantities at the vane axis unless
/// named "motor"): J alpha'' = tau - c alpha', tau = N sat((K_p (alpha_c - alpha) - K_d alpha')/N,
/// tau_m,max), J = J_v + N^2 J_m, K_p = J omega_n^2, K_d = max(0, 2 zeta omega_n J - c),
/// omega_n = 2 pi bandwidthHz; the angle stops at +-pi/2 (rate set to zero there). Unsaturated,
/// alpha follows alpha_c as J alpha'' + (c + K_d) alpha' + K_p alpha = K_p alpha_c.
struct VaneActuatorOptions {
  bool enabled = false;           ///< false: kinematic vanes (the angles jump to the command)
  double vaneInertia = 19.0;      ///< [kg m^2] J_v, vane about its gimbal axis
  double motorInertia = 1e-5;     ///< [kg m^2] J_m, motor rotor
  double gearRatio = 100.0;       ///< [-] N, motor turns per vane turn
  double damping = 0.5;           ///< [N m s/rad] c, viscous, at the vane axis
  double motorTorqueLimit = 0.1;  ///< [N m] tau_m,max, at the motor
  double bandwidthHz = 1.0;       ///< [Hz] servo natural frequency omega_n / (2 pi)
  double dampingRatio = 0.7;      ///< [-] zeta of the unsaturated servo
  double stepsPerPeriod = 100.0;  ///< [-] RK4 steps per servo period 1/bandwidthHz

  /// Throws sail::InputError naming the option, its value and the valid range.
  void validate() const;
  double axisInertia() const { return vaneInertia + gearRatio * gearRatio * motorInertia; }
  double omegaN() const;      ///< [rad/s]
  double kp() const;          ///< [N m/rad]
  double kd() const;          ///< [N m s/rad]
  double torqueLimit() const  ///< [N m] at the vane axis, N tau_m,max
  {
    return gearRatio * motorTorqueLimit;
  }
};

/// The accumulated cost of one vane.
struct VaneActuationTotals {
  std::array<double, 2> travel{0, 0};  ///< [rad] integral of |alpha_dot| per axis (alpha1, alpha2)
  long seamFlips = 0;                  ///< commands whose alpha1 jumps by more than pi/2
  double rateLimitedTime = 0;          ///< [s] intervals with an axis at the slew-rate limit
  double saturatedTime = 0;            ///< [s] intervals with the force demand not met
  double torqueLimitedTime = 0;  ///< [s] servo at its torque limit, the longer axis (actuator)
  double work = 0;               ///< [J] integral of |tau alpha_dot|, both axes (actuator)
};

/// Everything the cost accounting carries from one update to the next (checkpointed with the
/// run): the totals, the last command and the actuator's state.
struct ActuationRecord {
  std::array<VaneActuationTotals, 4> vanes;
  long updates = 0;
  VaneAngleVector lastCommand = VaneAngleVector::Zero();  ///< [rad]
  VaneAngleVector angle = VaneAngleVector::Zero();        ///< [rad] actuator angle (actuator only)
  VaneAngleVector rate = VaneAngleVector::Zero();         ///< [rad/s] its rate (actuator only)
};

/// What one control update did, for the accounting.
struct ActuationUpdate {
  VaneAngleVector previous;  ///< [rad] the angles the vanes held before the update
  VaneAngleVector command;   ///< [rad] the allocation's output (after slew limit and lag)
  double period = 0;         ///< [s] the control period 1/rate: the time the update holds
  std::array<bool, 4> saturated{false, false, false, false};    ///< demand not met, per vane
  std::array<bool, 4> rateLimited{false, false, false, false};  ///< slew-limited, per vane
};

/// Kinematic vanes: the vanes jump from \p u.previous to \p u.command; adds the jump to the
/// travel, counts a seam flip when |delta alpha1| > pi/2 (from the previous command), and adds
/// u.period to the flagged times. Returns u.command.
VaneAngleVector recordKinematicUpdate(ActuationRecord& rec, const ActuationUpdate& u);

/// Actuated vanes: the actuator, at (rec.angle, rec.rate) (at the first update: at
/// \p u.previous, at rest), follows u.command held for u.period (RK4, fixed steps);
/// travel, work and the torque-limited time are integrated over the steps; seam flips and the
/// flagged times as recordKinematicUpdate. Returns the mean actuator angle over the period
/// (what the vanes hold for the sail's forces until the next update).
VaneAngleVector recordActuatedUpdate(ActuationRecord& rec, const ActuationUpdate& u,
                                     const VaneActuatorOptions& o);

/// One axis of the actuator: state (angle, rate) advanced by \p duration with the command
/// held; \p travel, \p work and \p torqueLimited (time) accumulate. Returns the mean angle over
/// the duration (trapezoid over the steps).
double advanceVaneAxis(const VaneActuatorOptions& o, double command, double duration, double& angle,
                       double& rate, double& travel, double& work, double& torqueLimited);

}  // namespace sail
