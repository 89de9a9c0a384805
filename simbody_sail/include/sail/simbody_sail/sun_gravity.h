#pragma once
/// \file sun_gravity.h
/// The Sun's point-mass gravity on the sail body, for heliocentric runs (docs/mission.md): the
/// Sun sits at the origin of Ground (I), and the body feels F = -mu m p / |p|^3 at its mass
/// centre p, with potential energy -mu m / |p|.
///
/// Left out, with their size for the 150 m sail at 1 AU: the gravity-gradient torque
/// (3 mu / r^3 |J_zz - J_xx| ~ 1e-13 N m per 1e5 kg m^2 of inertia difference, against
/// vane torques of 1e-3 N m) and the tidal forcing of the modes (its acceleration differences
/// across 150 m are ~1e-11 m/s^2).

#include <Simbody.h>

namespace sail {

/// Force::Custom implementation: add with SimTK::Force::Custom(forces, new SunGravity(body, mu)).
class SunGravity : public SimTK::Force::Custom::Implementation {
 public:
  /// \p mu [m^3/s^2] > 0 (throws sail::InputError otherwise); \p body carries the whole mass
  /// with its mass centre at the body origin (as FlexibleSail::makeSailBody makes it).
  SunGravity(const SimTK::MobilizedBody& body, double mu);

  void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>& bodyForces,
                 SimTK::Vector_<SimTK::Vec3>& particleForces,
                 SimTK::Vector& mobilityForces) const override;
  /// -mu m / |p| [J].
  SimTK::Real calcPotentialEnergy(const SimTK::State& s) const override;
  /// The gravitational acceleration [m/s^2] at \p p_I (Sun at the origin).
  static SimTK::Vec3 calcAcceleration(const SimTK::Vec3& p_I, double mu);

 private:
  SimTK::MobilizedBody body_;
  double mu_;
};

}  // namespace sail
