// Orbits (mission/): elements and states round-trip; Kepler's invariants over ten orbits; an
// ideal sail facing the Sun is a body in the reduced gravity mu (1 - beta); the cone angle of
// Pontryagin's condition against its closed forms and a dense search.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "sail/common/errors.h"
#include "sail/mission/min_time_transfer.h"
#include "sail/mission/orbit.h"

namespace sm = sail::mission;

namespace {
constexpr double kPi = 3.14159265358979323846;
}

TEST(Orbit, CanonicalUnitsAreThoseOfTheSunAndTheAu) {
  // 58.13 days; 5.930 mm/s^2 (mu/AU^2), so Kelley's 0.17 is 1.008 mm/s^2.
  EXPECT_NEAR(sm::canonicalTime_s() / sm::kDay, 58.132, 1e-3);
  EXPECT_NEAR(sm::canonicalAcceleration_m_s2() * 1e3, 5.9301, 1e-4);
}

TEST(Orbit, ElementsRoundTripThroughTheState) {
  const sm::OrbitElements el{1.7, 0.31, 0.4, 1.1, 2.3, 0.7};
  const sm::OrbitElements back = sm::elementsFromState(sm::stateFromElements(el, 1.0), 1.0);
  EXPECT_NEAR(back.a, el.a, 1e-12);
  EXPECT_NEAR(back.e, el.e, 1e-12);
  EXPECT_NEAR(back.i, el.i, 1e-12);
  EXPECT_NEAR(back.raan, el.raan, 1e-12);
  EXPECT_NEAR(back.argp, el.argp, 1e-12);
  EXPECT_NEAR(back.nu, el.nu, 1e-12);
}

TEST(Orbit, KeplerOrbitKeepsEnergyAndAngularMomentumOverTenOrbits) {
  const double mu = 1.0;
  const sm::OrbitElements el{1.3, 0.3, 0.2, 0.5, 1.0, 0.0};
  const sm::CartesianState s0 = sm::stateFromElements(el, mu);
  const double period = 2 * kPi * std::pow(el.a, 1.5);
  const sm::CartesianState s1 =
      sm::propagatePointMassSail(s0, mu, 0.0, 1.0, {}, 10 * period, 10 * 20000);
  const double e0 = sm::specificEnergy(s0, mu), e1 = sm::specificEnergy(s1, mu);
  EXPECT_LT(std::abs(e1 / e0 - 1), 1e-10);
  const Eigen::Vector3d h0 = s0.r.cross(s0.v), h1 = s1.r.cross(s1.v);
  EXPECT_LT((h1 - h0).norm() / h0.norm(), 1e-10);
  // Ten whole periods later it is back at periapsis (Kepler's third law).
  EXPECT_LT((s1.r - s0.r).norm() / s0.r.norm(), 1e-8);
}

TEST(Orbit, SailFacingTheSunMovesInReducedGravity) {
  // Lightness number beta = a_c / (mu / r_ref^2): the circular speed is sqrt(mu (1 - beta)/r).
  const double mu = 1.0, beta = 0.17, r = 1.2;
  sm::CartesianState s0{{r, 0, 0}, {0, std::sqrt(mu * (1 - beta) / r), 0}};
  const sm::SteeringLaw faceSun = [](double, const sm::CartesianState& s) {
    return Eigen::Vector3d(s.r.normalized());
  };
  const double period = 2 * kPi * std::sqrt(r * r * r / (mu * (1 - beta)));
  const sm::CartesianState s1 =
      sm::propagatePointMassSail(s0, mu, beta * mu, 1.0, faceSun, 3 * period, 3 * 20000);
  EXPECT_NEAR(s1.r.norm(), r, 1e-10);
  EXPECT_NEAR(s1.v.norm(), s0.v.norm(), 1e-10);
  EXPECT_LT((s1.r - s0.r).norm(), 1e-8);
}

TEST(Orbit, ConeAndClockAnglesGiveTheNormal) {
  const sm::CartesianState s{{2, 0, 0}, {0, 0.7, 0}};
  EXPECT_LT((sm::sailNormalFromConeClock(s, 0, 1) - Eigen::Vector3d::UnitX()).norm(), 1e-15);
  // Cone 90 deg, clock 90 deg: along the motion; clock 0: along the orbit normal.
  EXPECT_LT((sm::sailNormalFromConeClock(s, kPi / 2, kPi / 2) - Eigen::Vector3d::UnitY()).norm(),
            1e-15);
  EXPECT_LT((sm::sailNormalFromConeClock(s, kPi / 2, 0) - Eigen::Vector3d::UnitZ()).norm(), 1e-15);
}

TEST(Orbit, SailBehindTheSunLineGivesNoThrust) {
  EXPECT_EQ(sm::idealSailAcceleration({1, 0, 0}, {-1, 0, 0}, 0.2, 1.0).norm(), 0.0);
  EXPECT_NEAR(sm::idealSailAcceleration({2, 0, 0}, {1, 0, 0}, 0.2, 1.0).x(), 0.05, 1e-15);
}

TEST(Orbit, OpenOrbitAndBadElementsAreRefusedWithTheirValues) {
  const sm::CartesianState hyperbolic{{1, 0, 0}, {0, 1.5, 0}};
  try {
    sm::elementsFromState(hyperbolic, 1.0);
    FAIL() << "a hyperbolic state gave elements";
  } catch (const sail::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a closed orbit"), std::string::npos) << e.what();
  }
  EXPECT_THROW(sm::elementsFromState({{0, 0, 0}, {0, 1, 0}}, 1.0), sail::InputError);
  EXPECT_THROW(sm::stateFromElements({1, 1.2, 0, 0, 0, 0}, 1.0), sail::InputError);
  EXPECT_THROW(sm::stateFromElements({-1, 0.1, 0, 0, 0, 0}, 1.0), sail::InputError);
}

TEST(ConeAngle, ClosedFormsOfTheClassicCases) {
  // Only a radial costate: face the Sun. Only a transverse one: tan a = 1/sqrt(2) (35.26 deg),
  // the angle of the largest transverse thrust, of the sign that helps.
  EXPECT_NEAR(sm::optimalConeAngle(-1, 0), 0, 1e-15);
  EXPECT_NEAR(sm::optimalConeAngle(0, -1), std::atan(1 / std::sqrt(2.0)), 1e-15);
  EXPECT_NEAR(sm::optimalConeAngle(0, 1), -std::atan(1 / std::sqrt(2.0)), 1e-15);
  // A radial costate of the wrong sign and no transverse one: edge-on (no thrust is best).
  EXPECT_NEAR(std::abs(sm::optimalConeAngle(1, 0)), kPi / 2, 1e-15);
}

TEST(ConeAngle, MatchesADenseSearchAtEveryRatioOfCostates) {
  const auto g = [](double lu, double lv, double a) {
    return std::pow(std::cos(a), 2) * (lu * std::cos(a) + lv * std::sin(a));
  };
  for (int k = 0; k < 360; ++k) {
    const double psi = 2 * kPi * (k + 0.37) / 360;
    const double lu = std::cos(psi), lv = std::sin(psi);
    double best = 1e300;
    for (int j = 0; j <= 20000; ++j) best = std::min(best, g(lu, lv, kPi * (j / 20000.0 - 0.5)));
    const double a = sm::optimalConeAngle(lu, lv);
    EXPECT_LE(g(lu, lv, a), best + 1e-12) << "psi " << psi;
    EXPECT_GE(a, -kPi / 2);
    EXPECT_LE(a, kPi / 2);
  }
}
