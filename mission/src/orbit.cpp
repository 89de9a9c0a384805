#include "sail/mission/orbit.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "sail/common/errors.h"

namespace sail::mission {

namespace {

constexpr double kPi = 3.14159265358979323846;

/// atan2 folded into [0, 2 pi).
double angle0To2Pi(double y, double x) {
  const double a = std::atan2(y, x);
  return a < 0 ? a + 2 * kPi : a;
}

}  // namespace

double canonicalTime_s() { return std::sqrt(kAu * kAu * kAu / kMuSun); }

double canonicalAcceleration_m_s2() { return kMuSun / (kAu * kAu); }

double specificEnergy(const CartesianState& s, double mu) {
  return 0.5 * s.v.squaredNorm() - mu / s.r.norm();
}

OrbitElements elementsFromState(const CartesianState& s, double mu) {
  const double r = s.r.norm();
  if (!s.r.allFinite() || !s.v.allFinite() || !(r > 0))
    throw InputError("orbit state: position |r| = " + formatNumber(r) +
                     " and velocity must be finite with |r| > 0");
  const Eigen::Vector3d h = s.r.cross(s.v);
  const Eigen::Vector3d evec = s.v.cross(h) / mu - s.r / r;
  OrbitElements el;
  el.e = evec.norm();
  const double energy = specificEnergy(s, mu);
  if (!(energy < 0) || !(el.e < 1))
    throw InputError("orbit state: energy " + formatNumber(energy) + " and eccentricity " +
                     formatNumber(el.e) + ": not a closed orbit (needs energy < 0, e < 1)");
  el.a = -mu / (2 * energy);
  const double hn = h.norm();
  el.i = std::acos(std::clamp(h.z() / hn, -1.0, 1.0));
  const Eigen::Vector3d node = Eigen::Vector3d::UnitZ().cross(h);  // towards the ascending node
  const bool equatorial = node.norm() < 1e-12 * hn;
  const bool circular = el.e < 1e-12;
  const Eigen::Vector3d nodeHat = equatorial ? Eigen::Vector3d::UnitX() : node.normalized();
  const Eigen::Vector3d hHat = h / hn;
  el.raan = equatorial ? 0.0 : angle0To2Pi(nodeHat.y(), nodeHat.x());
  // Angles in the orbit plane, measured from the node line about h.
  const auto planeAngle = [&](const Eigen::Vector3d& w) {
    return angle0To2Pi(hHat.dot(nodeHat.cross(w)), nodeHat.dot(w));
  };
  el.argp = circular ? 0.0 : planeAngle(evec);
  el.nu = circular ? planeAngle(s.r) : angle0To2Pi(hHat.dot(evec.cross(s.r)), evec.dot(s.r));
  return el;
}

CartesianState stateFromElements(const OrbitElements& el, double mu) {
  checkRange("orbit elements", "a", el.a, Range{0, INFINITY, true, true});
  checkRange("orbit elements", "e", el.e, Range{0, 1, false, true});
  checkRange("orbit elements", "i", el.i, Range{0, kPi});
  const double p = el.a * (1 - el.e * el.e);
  const double rad = p / (1 + el.e * std::cos(el.nu));
  const Eigen::Vector3d rPf(rad * std::cos(el.nu), rad * std::sin(el.nu), 0);
  const double k = std::sqrt(mu / p);
  const Eigen::Vector3d vPf(-k * std::sin(el.nu), k * (el.e + std::cos(el.nu)), 0);
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(el.raan, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(el.i, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(el.argp, Eigen::Vector3d::UnitZ()))
                                .toRotationMatrix();
  return CartesianState{R * rPf, R * vPf};
}

Eigen::Vector3d idealSailAcceleration(const Eigen::Vector3d& r, const Eigen::Vector3d& n,
                                      double a_c, double r_ref) {
  const double rn = r.norm();
  const double c = r.dot(n) / rn;
  if (!(c > 0)) return Eigen::Vector3d::Zero();
  const double scale = r_ref / rn;
  return a_c * scale * scale * c * c * n;
}

Eigen::Vector3d sailNormalFromConeClock(const CartesianState& s, double cone, double clock) {
  const Eigen::Vector3d rHat = s.r.normalized();
  const Eigen::Vector3d hHat = s.r.cross(s.v).normalized();
  const Eigen::Vector3d tHat = hHat.cross(rHat);
  return std::cos(cone) * rHat + std::sin(cone) * (std::cos(clock) * hHat + std::sin(clock) * tHat);
}

CartesianState propagatePointMassSail(const CartesianState& s0, double mu, double a_c, double r_ref,
                                      const SteeringLaw& law, double duration, int steps) {
  checkRange("point-mass propagation", "steps", steps, Range{1, 1e9});
  using V6 = Eigen::Matrix<double, 6, 1>;
  const auto f = [&](double t, const V6& y) {
    const CartesianState s{y.head<3>(), y.tail<3>()};
    const double r = s.r.norm();
    Eigen::Vector3d acc = -mu / (r * r * r) * s.r;
    if (law && a_c != 0) acc += idealSailAcceleration(s.r, law(t, s), a_c, r_ref);
    V6 d;
    d << s.v, acc;
    return d;
  };
  V6 y;
  y << s0.r, s0.v;
  const double h = duration / steps;
  for (int k = 0; k < steps; ++k) {
    const double t = k * h;
    const V6 k1 = f(t, y), k2 = f(t + h / 2, y + h / 2 * k1), k3 = f(t + h / 2, y + h / 2 * k2),
             k4 = f(t + h, y + h * k3);
    y += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return CartesianState{y.head<3>(), y.tail<3>()};
}

}  // namespace sail::mission
