#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "sail/common/errors.h"
#include "sail/geometry/constants.h"
#include "sail/studies/study.h"

namespace sail::study {

namespace {
constexpr double kDeg = kDegToRad;
}  // namespace

std::uint64_t mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

std::uint64_t deriveSeed(std::uint64_t master, std::uint64_t index) {
  return mix64(mix64(master) ^ mix64(index ^ 0x5bd1e9955bd1e995ull));
}

std::uint64_t hashText(const std::string& text, std::uint64_t h) {
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::uint64_t Random::next() {
  state_ += 0x9e3779b97f4a7c15ull;
  std::uint64_t z = state_;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

double Random::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

double Random::uniformOpen() {
  double u;
  do u = uniform();
  while (u <= 0.0);
  return u;
}

double Random::normal() {
  if (haveSpare_) {
    haveSpare_ = false;
    return spare_;
  }
  const double u1 = uniformOpen(), u2 = uniform();
  const double r = std::sqrt(-2.0 * std::log(u1));
  spare_ = r * std::sin(2 * kPi * u2);
  haveSpare_ = true;
  return r * std::cos(2 * kPi * u2);
}

std::string Value::yaml() const {
  if (numbers.empty()) return text;
  auto num = [](double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", v);
    return std::string(b);
  };
  if (numbers.size() == 1) return num(numbers[0]);
  std::string s = "[";
  for (size_t i = 0; i < numbers.size(); ++i) s += (i ? ", " : "") + num(numbers[i]);
  return s + "]";
}

Eigen::Matrix3d rotationFromEuler123(const Eigen::Vector3d& e) {
  return (Eigen::AngleAxisd(e[0], Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(e[1], Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(e[2], Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

Eigen::Vector3d euler123FromRotation(const Eigen::Matrix3d& R) {
  // R = Rx(a) Ry(b) Rz(c): R(0,2) = sin b, R(1,2) = -sin a cos b, R(2,2) = cos a cos b,
  // R(0,1) = -cos b sin c, R(0,0) = cos b cos c.
  const double b = std::asin(std::max(-1.0, std::min(1.0, R(0, 2))));
  const double a = std::atan2(-R(1, 2), R(2, 2));
  const double c = std::atan2(-R(0, 1), R(0, 0));
  return {a, b, c};
}

double rotationAngle(const Eigen::Matrix3d& Ra, const Eigen::Matrix3d& Rb) {
  const Eigen::Matrix3d D = Ra.transpose() * Rb;
  return Eigen::AngleAxisd(D).angle();
}

namespace {

Eigen::Vector3d randomUnit(Random& rng) {
  // Uniform on the sphere: z uniform in [-1, 1], azimuth uniform.
  const double z = 2 * rng.uniform() - 1, phi = 2 * kPi * rng.uniform();
  const double r = std::sqrt(std::max(0.0, 1 - z * z));
  return {r * std::cos(phi), r * std::sin(phi), z};
}

double drawScalar(const Dispersion& d, int i, Random& rng, double base) {
  const double mean = d.meanFromBase ? base : d.mean[i], sd = d.stddev[i];
  double x = 0;
  switch (d.kind) {
    case Dispersion::Kind::Normal:
      x = mean + sd * rng.normal();
      break;
    case Dispersion::Kind::Uniform:
      x = d.low[i] + (d.high[i] - d.low[i]) * rng.uniform();
      break;
    case Dispersion::Kind::TruncatedNormal: {
      // Rejection from the normal; parseStudy limits the bounds to keep the acceptance rate
      // above ~1e-3 (at least one bound within 3 std of the mean, or a window >= 0.01 std).
      for (int k = 0;; ++k) {
        x = mean + sd * rng.normal();
        if (x >= d.low[i] && x <= d.high[i]) break;
        if (k > 1000000)
          throw sail::NumericalError(d.key + ": truncated normal rejection did not converge");
      }
      break;
    }
    default:
      throw std::logic_error("drawScalar: not a scalar kind");
  }
  return d.relative ? base * x : x;
}

}  // namespace

Value draw(const Dispersion& d, std::uint64_t runSeed, const std::vector<double>& base) {
  Random rng(deriveSeed(runSeed, hashText(d.key)));
  Value v;
  if (d.kind == Dispersion::Kind::Choice) {
    const size_t k = static_cast<size_t>(rng.uniform() * d.choices.size());
    v.text = d.choices[std::min(k, d.choices.size() - 1)];
    return v;
  }
  if (d.kind == Dispersion::Kind::Rotation) {
    if (base.size() != 3) throw sail::InputError(d.key + ": rotation needs a 3-vector base");
    const Eigen::Vector3d b(base[0], base[1], base[2]);
    const double angle = d.angleDeg * kDeg;
    if (d.vectorKind == Dispersion::VectorKind::Euler) {
      const Eigen::Vector3d axis = randomUnit(rng);
      const Eigen::Matrix3d R0 = rotationFromEuler123(b * kDeg);
      // Perturbation about a body axis: R = R0 * Rot(axis, angle); angle(R0, R) = angle.
      const Eigen::Matrix3d R = R0 * Eigen::AngleAxisd(angle, axis).toRotationMatrix();
      const Eigen::Vector3d e = euler123FromRotation(R) / kDeg;
      v.numbers = {e[0], e[1], e[2]};
    } else {
      const Eigen::Vector3d n = b.normalized();
      // A unit vector perpendicular to n, uniformly distributed around it.
      Eigen::Vector3d t = n.unitOrthogonal();
      const Eigen::Vector3d t2 = n.cross(t);
      const double phi = 2 * kPi * rng.uniform();
      const Eigen::Vector3d axis = std::cos(phi) * t + std::sin(phi) * t2;
      const Eigen::Vector3d r = Eigen::AngleAxisd(angle, axis) * n;
      v.numbers = {r[0], r[1], r[2]};
    }
    return v;
  }
  for (int i = 0; i < d.dim; ++i) {
    const double bi = i < static_cast<int>(base.size()) ? base[i] : 0.0;
    v.numbers.push_back(drawScalar(d, i, rng, bi));
  }
  return v;
}

}  // namespace sail::study
