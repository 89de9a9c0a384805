// Tests of srp.h: optical models against McInnes' closed forms written independently here,
// the vane normal against an explicit rotation product, and the boom-tip frames of docs/theory.md section 3.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "sail/simbody_sail/srp.h"

namespace sail {
namespace {

constexpr double kP = 4.56e-6;  // [Pa]
constexpr double kTol = 1e-18;  // [Pa] absolute; tractions are ~1e-5 Pa

// Sun in the x-z plane at angle th from +z (th > pi/2: behind the surface).
Eigen::Vector3d sunAt(double th) { return {std::sin(th), 0.0, std::cos(th)}; }

TEST(IdealReflector, NormalForceCosSquaredAwayFromSun) {
  const IdealReflector model;
  const Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  for (double th : {0.0, 0.3, 1.0, 1.5, M_PI / 2, 2.0, 2.8, M_PI}) {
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
  for (double th : {0.0, 0.7, M_PI / 2, 2.5}) {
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
  for (double th : {0.0, 0.5, 1.4, M_PI / 2, 1.8, 2.6, M_PI}) {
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

TEST(VaneNormal, EqualsR1TimesR2TimesE3) {
  for (double a1 : {-1.5, -0.4, 0.0, 0.9, M_PI / 2})
    for (double a2 : {-M_PI / 2, -0.7, 0.0, 0.3, 1.2}) {
      const Eigen::Vector3d expected =
          Eigen::AngleAxisd(a1, Eigen::Vector3d::UnitX()) *
          (Eigen::AngleAxisd(a2, Eigen::Vector3d::UnitY()) * Eigen::Vector3d::UnitZ());
      EXPECT_NEAR((calcVaneNormal_K(a1, a2) - expected).norm(), 0.0, 1e-15);
    }
}

TEST(BoomFrames, MatchDesignSection3) {
  // b1 = d_i outward, b3 = x3, b2 = +x2, -x1, -x2, +x1 for booms 1..4.
  const Eigen::Vector3d d[4] = {{1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};
  const Eigen::Vector3d b2[4] = {{0, 1, 0}, {-1, 0, 0}, {0, -1, 0}, {1, 0, 0}};
  for (int i = 1; i <= 4; ++i) {
    const Eigen::Matrix3d R = calcR_BK(i);
    EXPECT_NEAR((R.col(0) - d[i - 1]).norm(), 0.0, 1e-15);
    EXPECT_NEAR((R.col(1) - b2[i - 1]).norm(), 0.0, 1e-15);
    EXPECT_NEAR((R.col(2) - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-15);
    EXPECT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-15);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-15);
  }
  EXPECT_THROW(calcR_BK(0), std::invalid_argument);
  EXPECT_THROW(calcR_BK(5), std::invalid_argument);
}

TEST(SolarPressure, DirectionAndInverseSquare) {
  SolarPressure sun;
  sun.s_I = Eigen::Vector3d(0, 3, 4);
  EXPECT_NEAR((sun.calcSunDirection_I(0) - Eigen::Vector3d(0, 0.6, 0.8)).norm(), 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(sun.calcPressure(10.0), 4.56e-6);
  sun.distanceAU_of_t = [](double t) { return 1.0 + t; };
  EXPECT_NEAR(sun.calcPressure(1.0), 4.56e-6 / 4.0, 1e-20);
  sun.s_I_of_t = [](double t) { return Eigen::Vector3d(std::cos(t), std::sin(t), 0); };
  EXPECT_NEAR((sun.calcSunDirection_I(M_PI / 2) - Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-15);
  sun.distanceAU_of_t = [](double) { return 0.0; };
  EXPECT_THROW(sun.calcPressure(0.0), std::invalid_argument);
  SolarPressure bad;
  bad.s_I.setZero();
  EXPECT_THROW(bad.calcSunDirection_I(0.0), std::invalid_argument);
}

}  // namespace
}  // namespace sail
