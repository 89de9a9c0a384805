#pragma once
/// \file orbit.h
/// Heliocentric two-body motion of a point-mass sail: constants, canonical units, classical
/// orbit elements, and the thrust of an ideal flat sail (docs/mission.md).
///
/// Canonical units: length 1 AU, time sqrt(AU^3/mu_Sun) (58.13 days, one radian of a circular
/// 1 AU orbit), so mu = 1 and the circular speed at 1 AU is 1. An ideal flat sail at cone angle
/// alpha (between the sail normal and the Sun-sail line) and distance r feels
/// (a_c / r^2) cos^2(alpha) along its normal, a_c being its characteristic acceleration (at
/// 1 AU, facing the Sun).

#include <Eigen/Core>
#include <functional>

namespace sail::mission {

/// The Sun's gravitational parameter [m^3/s^2] (IAU 2009 / DE430 TDB-compatible value).
constexpr double kMuSun = 1.32712440018e20;
/// The astronomical unit [m] (IAU 2012 Resolution B2, exact).
constexpr double kAu = 1.495978707e11;
/// Seconds per day.
constexpr double kDay = 86400.0;

/// The canonical time unit sqrt(AU^3/mu) [s].
double canonicalTime_s();
/// The canonical acceleration unit mu/AU^2 [m/s^2] (5.930 mm/s^2).
double canonicalAcceleration_m_s2();

/// Position and velocity in an inertial frame (any consistent units with \p mu).
struct CartesianState {
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
};

/// Classical elements of a closed (elliptic) orbit. Angles in radians. For a circular orbit
/// the argument of periapsis is 0 and the true anomaly is counted from the ascending node (or
/// from the x axis when the orbit is also equatorial).
struct OrbitElements {
  double a = 1;     ///< semi-major axis
  double e = 0;     ///< eccentricity, [0, 1)
  double i = 0;     ///< inclination, [0, pi]
  double raan = 0;  ///< right ascension of the ascending node
  double argp = 0;  ///< argument of periapsis
  double nu = 0;    ///< true anomaly
};

/// The elements of the orbit through \p s about a centre of parameter \p mu. Throws
/// sail::InputError for r <= 0, a non-finite state, or an orbit that is not closed (e >= 1):
/// the message names the energy and the eccentricity.
OrbitElements elementsFromState(const CartesianState& s, double mu);

/// The state on the orbit \p el about a centre of parameter \p mu. Throws sail::InputError for
/// a <= 0, e outside [0, 1) or i outside [0, pi].
CartesianState stateFromElements(const OrbitElements& el, double mu);

/// Specific orbital energy v^2/2 - mu/r.
double specificEnergy(const CartesianState& s, double mu);

/// The acceleration of an ideal flat sail of characteristic acceleration \p a_c (at distance
/// \p r_ref from the Sun) with unit normal \p n at position \p r (Sun at the origin):
/// a_c (r_ref/|r|)^2 (r_hat . n)^2 n if the sail faces the Sun (r_hat . n > 0), else zero.
Eigen::Vector3d idealSailAcceleration(const Eigen::Vector3d& r, const Eigen::Vector3d& n,
                                      double a_c, double r_ref);

/// The unit sail normal at cone angle \p cone (from the Sun-sail line r_hat) and clock angle
/// \p clock (about r_hat, from the orbit normal h_hat towards the transverse direction
/// t_hat = h_hat x r_hat): n = cos(cone) r_hat + sin(cone) (cos(clock) h_hat + sin(clock) t_hat).
/// clock = pi/2 tilts the sail in the orbit plane, towards the direction of motion.
Eigen::Vector3d sailNormalFromConeClock(const CartesianState& s, double cone, double clock);

/// The sail's normal as a function of time and state: a steering law.
using SteeringLaw = std::function<Eigen::Vector3d(double t, const CartesianState& s)>;

/// Propagates a point-mass sail (two-body gravity \p mu plus idealSailAcceleration with
/// \p a_c at \p r_ref, normal from \p law) over \p duration with \p steps fixed RK4 steps.
/// An empty \p law or a_c = 0 gives Kepler motion.
CartesianState propagatePointMassSail(const CartesianState& s0, double mu, double a_c, double r_ref,
                                      const SteeringLaw& law, double duration, int steps);

}  // namespace sail::mission
