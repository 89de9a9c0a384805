#include "sail/simbody_sail/sun_gravity.h"

#include <cmath>

#include "sail/common/errors.h"

namespace sail {

SunGravity::SunGravity(const SimTK::MobilizedBody& body, double mu) : body_(body), mu_(mu) {
  if (!(mu > 0) || !std::isfinite(mu))
    throw sail::InputError("SunGravity: mu = " + sail::formatNumber(mu) +
                           " m^3/s^2 must be finite and > 0");
}

SimTK::Vec3 SunGravity::calcAcceleration(const SimTK::Vec3& p_I, double mu) {
  const double r = p_I.norm();
  if (!(r > 0) || !std::isfinite(r))
    throw sail::InputError("SunGravity: the sail's distance from the Sun |p| = " +
                           sail::formatNumber(r) + " m must be finite and > 0");
  return (-mu / (r * r * r)) * p_I;
}

void SunGravity::calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>& bodyForces,
                           SimTK::Vector_<SimTK::Vec3>&, SimTK::Vector&) const {
  const double m = body_.getBodyMass(s);
  // The body origin is the mass centre (makeSailBody): no torque about it.
  body_.applyForceToBodyPoint(
      s, SimTK::Vec3(0), m * calcAcceleration(body_.getBodyOriginLocation(s), mu_), bodyForces);
}

SimTK::Real SunGravity::calcPotentialEnergy(const SimTK::State& s) const {
  return -mu_ * body_.getBodyMass(s) / body_.getBodyOriginLocation(s).norm();
}

}  // namespace sail
