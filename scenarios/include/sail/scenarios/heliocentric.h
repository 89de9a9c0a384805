#pragma once
/// \file heliocentric.h
/// Heliocentric runs (orbit.*, steering.*; docs/mission.md): the steering laws that give the
/// sail's attitude command on its orbit, the attitude that realises a sail normal, and the
/// orbit quantities the time series records.
///
/// Conventions: the Sun sits at the origin of I; n is the sail normal on the thrust side (an
/// ideal sail is pushed along n), so the sail faces the Sun when r_hat . n > 0. The membranes'
/// lit side is B +z, hence the attitude of a normal n has B z = -n. Cone angle: between n and
/// r_hat; clock angle: about r_hat from the orbit normal h_hat towards t_hat = h_hat x r_hat
/// (mission/orbit.h, sailNormalFromConeClock).

#include <Simbody.h>

#include <Eigen/Core>

#include "sail/mission/orbit.h"
#include "sail/scenarios/scenario_config.h"

namespace sail {

/// The sail normal the steering law \p st commands at time \p t [s] for the orbit state \p s
/// (SI units, Sun at the origin; \p mu [m^3/s^2] unused by the laws here but kept for
/// symmetry with the costate laws). Law fixed: cone/clock; table: linear interpolation in time,
/// ends held; locally_optimal: the cone angle in the plane of r_hat and v that maximises the
/// rate of the orbit's energy v . a for an ideal flat sail (mission::optimalConeAngle with
/// costates -(v_r, v_t)).
Eigen::Vector3d steeringNormal_I(const SteeringConfig& st, double t,
                                 const mission::CartesianState& s);

/// The attitude quaternion (w, x, y, z, B to I) whose B z is -n and whose B x is the orbit
/// normal projected onto the sail plane (the transverse direction when n is along h_hat).
Eigen::Vector4d attitudeForSailNormal(const Eigen::Vector3d& n_I, const mission::CartesianState& s);

/// Cone and clock angles [rad] of the normal n_I on the orbit state \p s.
Eigen::Vector2d coneClockOf(const Eigen::Vector3d& n_I, const mission::CartesianState& s);

/// The attitude command in the State: a discrete variable (a SimTK::Vector of 4, the target
/// quaternion) owned by a force-free element of the sail's force subsystem, so that a
/// checkpoint saves it with the rest of the State; and the periodic handler that updates it
/// from the steering law every steering.update_interval_s (the first update at t = 0).
class SteeringCommand : public SimTK::PeriodicEventHandler {
 public:
  /// Adds the command's element to \p forces (before the System is realized).
  SteeringCommand(SimTK::GeneralForceSubsystem& forces, const SimTK::MobilizedBody& body,
                  const SteeringConfig& steering);
  void handleEvent(SimTK::State& state, SimTK::Real accuracy, bool& shouldTerminate) const override;
  /// Sets the command for the State's time and orbit (also done by handleEvent).
  void update(SimTK::State& state) const;
  /// The current command (w, x, y, z).
  Eigen::Vector4d getTarget(const SimTK::State& state) const;

  class Element;

 private:
  SimTK::MobilizedBody body_;
  SteeringConfig steering_;
  const Element* element_ = nullptr;  // owned by the force subsystem
};

}  // namespace sail
