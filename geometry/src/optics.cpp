#include "sail/geometry/optics.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "sail/common/errors.h"
#include "sail/geometry/frames.h"

namespace sail {

Eigen::Vector3d IdealReflector::calcTraction(const Eigen::Vector3d& n, const Eigen::Vector3d& s,
                                             double P) const {
  const double c = s.dot(n);
  return -2.0 * P * c * std::abs(c) * n;
}

Eigen::Vector3d LinearNormalPressure::calcTraction(const Eigen::Vector3d& n,
                                                   const Eigen::Vector3d& s, double P) const {
  return -P * s.dot(n) * n;
}

FlatPlate::FlatPlate(double specular, double diffuse, double absorbed, bool doubleSided)
    : specular_(specular), diffuse_(diffuse), absorbed_(absorbed), doubleSided_(doubleSided) {
  auto check = [](const char* name, double v) {
    if (!(v >= 0.0 && v <= 1.0)) {
      std::ostringstream msg;
      msg << "FlatPlate: " << name << " fraction = " << v << " is outside the valid range [0, 1]";
      throw sail::InputError(msg.str());
    }
  };
  check("specular", specular);
  check("diffuse", diffuse);
  check("absorbed", absorbed);
  const double sum = specular + diffuse + absorbed;
  if (std::abs(sum - 1.0) > 1e-9) {
    std::ostringstream msg;
    msg << "FlatPlate: specular + diffuse + absorbed = " << sum << ", must be 1";
    throw sail::InputError(msg.str());
  }
}

// McInnes, Solar Sailing (1999), section 2.6, with photons arriving along -s:
//   absorbed  P cos(th) (-s)
//   specular  -2 P rho_s cos^2(th) n
//   diffuse   P rho_d cos(th) (-s - B_f n), B_f = 2/3 (Lambertian)
// where n is the lit side's normal (cos(th) = s.n > 0). A single-sided plate lit from behind
// (s.n < 0) is taken as a perfect absorber on its back face.
Eigen::Vector3d FlatPlate::calcTraction(const Eigen::Vector3d& n, const Eigen::Vector3d& s,
                                        double P) const {
  double c = s.dot(n);
  Eigen::Vector3d nLit = n;
  if (c < 0.0) {
    if (!doubleSided_) return P * c * s;  // absorbed on the back: P |c| (-s), c < 0
    nLit = -n;
    c = -c;
  }
  constexpr double kLambertian = 2.0 / 3.0;
  return -P * c *
         ((absorbed_ + diffuse_) * s + (2.0 * specular_ * c + kLambertian * diffuse_) * nLit);
}

namespace {
// |p_I| of a heliocentric sail, checked.
double sunDistance_m(const Eigen::Vector3d& p_I, double t) {
  const double r = p_I.norm();
  if (!(r > 0.0) || !std::isfinite(r)) {
    std::ostringstream msg;
    msg << "SolarPressure: the sail's distance from the Sun |p_I| = " << r << " m at t = " << t
        << " s must be finite and > 0";
    throw sail::InputError(msg.str());
  }
  return r;
}
}  // namespace

Eigen::Vector3d SolarPressure::calcSunDirection_I(double t, const Eigen::Vector3d& p_I) const {
  if (!sunAtOrigin) return calcSunDirection_I(t);
  return -p_I / sunDistance_m(p_I, t);
}

double SolarPressure::calcPressure(double t, const Eigen::Vector3d& p_I) const {
  if (!sunAtOrigin) return calcPressure(t);
  const double rAU = sunDistance_m(p_I, t) / kAstronomicalUnit;
  return pressure / (rAU * rAU);
}

Eigen::Vector3d SolarPressure::calcSunDirection_I(double t) const {
  if (sunAtOrigin)
    throw std::logic_error(
        "SolarPressure::calcSunDirection_I(t): the Sun is at the origin, "
        "give the sail's position");
  const Eigen::Vector3d s = s_I_of_t ? s_I_of_t(t) : s_I;
  const double norm = s.norm();
  if (!(norm > 0.0) || !std::isfinite(norm))
    throw sail::InputError("SolarPressure: Sun direction has zero or non-finite length");
  return s / norm;
}

double SolarPressure::calcPressure(double t) const {
  if (sunAtOrigin)
    throw std::logic_error(
        "SolarPressure::calcPressure(t): the Sun is at the origin, give the "
        "sail's position");
  if (!distanceAU_of_t) return pressure;
  const double r = distanceAU_of_t(t);
  if (!(r > 0.0) || !std::isfinite(r)) {
    std::ostringstream msg;
    msg << "SolarPressure: Sun distance " << r << " AU at t = " << t << " s must be > 0";
    throw sail::InputError(msg.str());
  }
  return pressure / (r * r);
}

Eigen::Vector3d calcIdealVaneForce_K(const Eigen::Vector3d& s_K, double alpha1, double alpha2,
                                     double pressure, double vaneArea) {
  const Eigen::Vector3d n = calcVaneNormal_K(alpha1, alpha2);
  const double c = s_K.dot(n);
  return -2.0 * pressure * vaneArea * c * std::abs(c) * n;
}

}  // namespace sail
