// Tests of sail/geometry/optics.h: optical models against McInnes' closed forms written
// independently here, the Sun's direction and inverse-square pressure, and the ideal vane force.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "sail/geometry/constants.h"
#include "sail/geometry/frames.h"
#include "sail/geometry/optics.h"

namespace sail {
namespace {

constexpr double kP = kSolarPressure1AU;  // [Pa]
constexpr double kTol = 1e-18;            // [Pa] absolute; tractions are ~1e-5 Pa

// Sun in the x-z plane at angle th from +z (th > pi/2: behind the surface).
Eigen::Vector3d sunAt(double th) { return {std::sin(th), 0.0, std::cos(th)}; }

TEST(IdealReflector, NormalForceCosSquaredAwayFromSun) {
  const IdealReflector model;
  const Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  for (double th : {0.0, 0.3, 1.0, 1.5, kPi / 2, 2.0, 2.8, kPi}) {
    const Eigen::Vector3d t = model.calcTraction(n, sunAt(th), kP);
    const double c = std::cos(th);
    // Magnitude 2 P cos^2, along -n when lit from the front, +n when lit from behind.
    const Eigen::Vector3d expected = (c >= 0 ? -1.0 : 1.0) * 2.0 * kP * c * c * n;
    EXPECT_NEAR((t - expected).norm(), 0.0, kTol) << "th = " << th;
    EXPECT_LE(t.dot(sunAt(th)), 1e-20) << "must push away from the Sun, th = " << th;
  }
}

TEST(LinearNormalPressure, LinearInCosine) {
  const LinearNormalPressure model;
  const Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  for (double th : {0.0, 0.7, kPi / 2, 2.5}) {
    const Eigen::Vector3d t = model.calcTraction(n, sunAt(th), kP);
    EXPECT_NEAR((t - Eigen::Vector3d(0, 0, -kP * std::cos(th))).norm(), 0.0, kTol);
  }
}

// McInnes (1999) eq. 2.30 style: with photon direction u = -s and the unit normal m of the
// dark side (m = -n lit), force/area = P (u.m) [(rho_a + rho_d) u + (2 rho_s (u.m) + Bf rho_d) m].
Eigen::Vector3d mcInnes(const Eigen::Vector3d& n, const Eigen::Vector3d& s, double rs, double rd,
                        double ra) {
  const Eigen::Vector3d u = -s;
  Eigen::Vector3d m = -n;
  if (u.dot(m) < 0) m = n;  // double-sided: the dark side is the one facing away from the Sun
  const double c = u.dot(m);
  return kP * c * ((ra + rd) * u + (2.0 * rs * c + 2.0 / 3.0 * rd) * m);
}

TEST(FlatPlate, MatchesMcInnesForMixedOptics) {
  const FlatPlate plate(0.6, 0.25, 0.15);
  const Eigen::Vector3d n = Eigen::Vector3d(0.2, -0.3, 0.9).normalized();
  for (double th : {0.0, 0.4, 1.2, 1.9, 2.9}) {
    const Eigen::Vector3d s = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) * sunAt(th);
    const Eigen::Vector3d t = plate.calcTraction(n, s, kP);
    EXPECT_NEAR((t - mcInnes(n, s, 0.6, 0.25, 0.15)).norm(), 0.0, kTol) << "th = " << th;
  }
}

TEST(FlatPlate, PureSpecularReducesToIdealReflector) {
  const FlatPlate plate(1.0, 0.0, 0.0);
  const IdealReflector ideal;
  const Eigen::Vector3d n = Eigen::Vector3d(0.1, 0.5, -0.8).normalized();
  for (double th : {0.0, 0.5, 1.4, kPi / 2, 1.8, 2.6, kPi}) {
    for (double phi : {0.0, 1.0, 2.5}) {
      const Eigen::Vector3d s = Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitZ()) * sunAt(th);
      EXPECT_NEAR((plate.calcTraction(n, s, kP) - ideal.calcTraction(n, s, kP)).norm(), 0.0, kTol);
    }
  }
}

TEST(FlatPlate, PureAbsorberPushesAlongLight) {
  const FlatPlate plate(0.0, 0.0, 1.0);
  const Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  const double th = 0.8;
  const Eigen::Vector3d t = plate.calcTraction(n, sunAt(th), kP);
  EXPECT_NEAR((t + kP * std::cos(th) * sunAt(th)).norm(), 0.0, kTol);
}

TEST(FlatPlate, SingleSidedBackIsAbsorber) {
  const FlatPlate plate(1.0, 0.0, 0.0, /*doubleSided=*/false);
  const Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  const double th = 2.5;  // behind
  const Eigen::Vector3d t = plate.calcTraction(n, sunAt(th), kP);
  EXPECT_NEAR((t - kP * std::abs(std::cos(th)) * (-sunAt(th))).norm(), 0.0, kTol);
}

TEST(FlatPlate, RejectsBadFractions) {
  try {
    FlatPlate(0.5, 0.5, 0.5);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("must be 1"), std::string::npos) << e.what();
  }
  try {
    FlatPlate(1.2, -0.2, 0.0);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("specular"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("[0, 1]"), std::string::npos) << e.what();
  }
}

TEST(SolarPressure, DirectionAndInverseSquare) {
  SolarPressure sun;
  sun.s_I = Eigen::Vector3d(0, 3, 4);
  EXPECT_NEAR((sun.calcSunDirection_I(0) - Eigen::Vector3d(0, 0.6, 0.8)).norm(), 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(sun.calcPressure(10.0), 4.56e-6);  // the paper's P is the default
  sun.distanceAU_of_t = [](double t) { return 1.0 + t; };
  EXPECT_NEAR(sun.calcPressure(1.0), kP / 4.0, 1e-20);
  sun.s_I_of_t = [](double t) { return Eigen::Vector3d(std::cos(t), std::sin(t), 0); };
  EXPECT_NEAR((sun.calcSunDirection_I(kPi / 2) - Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-15);
  sun.distanceAU_of_t = [](double) { return 0.0; };
  EXPECT_THROW(sun.calcPressure(0.0), std::invalid_argument);
  SolarPressure bad;
  bad.s_I.setZero();
  EXPECT_THROW(bad.calcSunDirection_I(0.0), std::invalid_argument);
}

// f_K = -2 P A (s.n)|s.n| n: the ideal reflector's traction times the area, the largest force
// 2 P A along -s when the vane faces the Sun, and no force edge-on.
TEST(IdealVaneForce, ClosedForms) {
  const double A = kPaperVaneArea;
  const IdealReflector ideal;
  for (double a1 : {-1.2, 0.0, 0.5})
    for (double a2 : {-0.9, 0.0, 0.3, kPi / 2}) {
      const Eigen::Vector3d s = Eigen::Vector3d(0.3, -0.4, 0.7).normalized();
      const Eigen::Vector3d f = calcIdealVaneForce_K(s, a1, a2, kP, A);
      EXPECT_NEAR((f - A * ideal.calcTraction(calcVaneNormal_K(a1, a2), s, kP)).norm(), 0.0, 1e-18);
    }
  // Facing the Sun (s = n): f = -2 P A s, front or back.
  const Eigen::Vector3d n = calcVaneNormal_K(0.4, -0.2);
  EXPECT_NEAR((calcIdealVaneForce_K(n, 0.4, -0.2, kP, A) + 2 * kP * A * n).norm(), 0.0, 1e-18);
  EXPECT_NEAR((calcIdealVaneForce_K(-n, 0.4, -0.2, kP, A) - 2 * kP * A * n).norm(), 0.0, 1e-18);
  // At 45 degrees: magnitude 2 P A cos^2(45 deg) = P A.
  const Eigen::Vector3d s45(std::sin(kPi / 4), 0, std::cos(kPi / 4));
  EXPECT_NEAR(calcIdealVaneForce_K(s45, 0, 0, kP, A).norm(), kP * A, 1e-18);
  // Edge-on: the Sun in the vane plane.
  EXPECT_NEAR(calcIdealVaneForce_K(Eigen::Vector3d::UnitX(), 0, 0, kP, A).norm(), 0.0, 1e-30);
}

TEST(Constants, PaperValues) {
  // Hassanpour & Damaren (2019): P = 4.56e-6 N/m^2, vane legs 15 m (A_v = 15^2 / 2).
  EXPECT_EQ(kSolarPressure1AU, 4.56e-6);
  EXPECT_EQ(kPaperVaneArea, 0.5 * 15.0 * 15.0);
  EXPECT_EQ(kPi, std::acos(-1.0));
  EXPECT_EQ(kDegToRad * 180.0, kPi);
}

}  // namespace
}  // namespace sail
