// The actuation cost accounting and the second-order vane actuator (vane_actuation.h) against
// closed forms: travel and seam flips of known vane histories, the unsaturated step response
// against the analytic second-order response, the torque-limited (constant acceleration) phase,
// and bad options. Cheap (well under a second).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "sail/controllers/vane_actuation.h"
#include "sail/geometry/constants.h"

namespace sail {
namespace {

constexpr double kDeg = kDegToRad;

ActuationUpdate update(const VaneAngleVector& prev, const VaneAngleVector& cmd, double period) {
  ActuationUpdate u;
  u.previous = prev;
  u.command = cmd;
  u.period = period;
  return u;
}

// Kinematic vanes: travel is the sum of the jumps; a zigzag of amplitude A from 0 over n
// updates travels A + 2 A (n - 1) on each axis.
TEST(VaneActuation, KinematicTravelOfAZigzagIsTheSumOfItsJumps) {
  ActuationRecord rec;
  VaneAngleVector held = VaneAngleVector::Zero();
  const double A = 10 * kDeg;
  const int n = 25;
  for (int k = 0; k < n; ++k) {
    VaneAngleVector cmd = VaneAngleVector::Constant((k % 2 ? -A : A));
    cmd[3] = 0.5 * cmd[3];  // vane 2 axis 2 at half amplitude
    held = recordKinematicUpdate(rec, update(held, cmd, 0.1));
  }
  const double expected = A + 2 * A * (n - 1);
  EXPECT_NEAR(rec.vanes[0].travel[0], expected, 1e-12);
  EXPECT_NEAR(rec.vanes[0].travel[1], expected, 1e-12);
  EXPECT_NEAR(rec.vanes[1].travel[1], 0.5 * expected, 1e-12);
  EXPECT_EQ(rec.updates, n);
  for (const auto& v : rec.vanes) EXPECT_EQ(v.seamFlips, 0);  // 20 deg jumps are no flips
}

// A seam flip is a commanded alpha1 jump of more than 90 deg: 85 -> -85 (170) and -80 -> 80
// (160) are, -85 -> -80 (5) and the 90 deg alpha2 jump are not.
TEST(VaneActuation, SeamFlipsCountAlpha1JumpsAboveNinetyDegrees) {
  ActuationRecord rec;
  VaneAngleVector held = VaneAngleVector::Zero();
  const double a1[] = {85, -85, -80, 80, 80, 89.9};
  for (double a : a1) {
    VaneAngleVector cmd = VaneAngleVector::Zero();
    cmd[0] = a * kDeg;               // vane 1 alpha1
    cmd[3] = a * kDeg;               // vane 2 alpha2: never a flip
    cmd[4] = 0.01 * held[4] + 0.02;  // vane 3 alpha1, small steps
    held = recordKinematicUpdate(rec, update(held, cmd, 1.0));
  }
  EXPECT_EQ(rec.vanes[0].seamFlips, 2);
  EXPECT_EQ(rec.vanes[1].seamFlips, 0);
  EXPECT_EQ(rec.vanes[2].seamFlips, 0);
  EXPECT_NEAR(rec.vanes[0].travel[0], (85 + 170 + 5 + 160 + 0 + 9.9) * kDeg, 1e-12);
}

TEST(VaneActuation, FlaggedTimesAreUpdatesTimesThePeriod) {
  ActuationRecord rec;
  const VaneAngleVector z = VaneAngleVector::Zero();
  for (int k = 0; k < 7; ++k) {
    ActuationUpdate u = update(z, z, 0.25);
    u.saturated = {k < 3, false, true, false};
    u.rateLimited = {false, k % 2 == 0, false, false};
    recordKinematicUpdate(rec, u);
  }
  EXPECT_DOUBLE_EQ(rec.vanes[0].saturatedTime, 0.75);
  EXPECT_DOUBLE_EQ(rec.vanes[2].saturatedTime, 1.75);
  EXPECT_DOUBLE_EQ(rec.vanes[1].rateLimitedTime, 1.0);
  EXPECT_DOUBLE_EQ(rec.vanes[3].saturatedTime + rec.vanes[3].rateLimitedTime, 0.0);
}

VaneActuatorOptions servo(double zeta) {
  VaneActuatorOptions o;
  o.enabled = true;
  o.vaneInertia = 2.0;
  o.motorInertia = 1e-4;
  o.gearRatio = 50;  // J = 2 + 2500e-4 = 2.25 kg m^2
  o.damping = 0.3;
  o.motorTorqueLimit = 1e6;  // never reached
  o.bandwidthHz = 0.5;
  o.dampingRatio = zeta;
  return o;
}

// Unsaturated, J a'' + (c + K_d) a' + K_p a = K_p a_c with zeta as given: the underdamped
// step response a(t) = A (1 - e^(-zeta w t) (cos w_d t + zeta/sqrt(1-zeta^2) sin w_d t)).
TEST(VaneActuator, StepResponseIsTheAnalyticSecondOrderResponse) {
  const VaneActuatorOptions o = servo(0.3);
  EXPECT_DOUBLE_EQ(o.axisInertia(), 2.25);
  const double A = 0.2, w = o.omegaN(), z = o.dampingRatio, wd = w * std::sqrt(1 - z * z);
  EXPECT_NEAR((o.damping + o.kd()) / (2 * o.axisInertia() * w), z, 1e-14);
  auto exact = [&](double t) {
    return A * (1 - std::exp(-z * w * t) *
                        (std::cos(wd * t) + z / std::sqrt(1 - z * z) * std::sin(wd * t)));
  };
  double angle = 0, rate = 0, travel = 0, work = 0, limited = 0;
  const double dt = 0.1;
  double worst = 0;
  for (int k = 1; k <= 100; ++k) {  // 10 s = 5 periods
    advanceVaneAxis(o, A, dt, angle, rate, travel, work, limited);
    worst = std::max(worst, std::abs(angle - exact(k * dt)));
  }
  EXPECT_LT(worst, 1e-6 * A);  // RK4 at 100 steps per period
  EXPECT_EQ(limited, 0.0);
  // The travel of an underdamped step: A plus twice each overshoot's excess beyond the final
  // value, i.e. A (1 + 2 sum_k e^(-k pi zeta / sqrt(1 - zeta^2))) over the peaks so far.
  double expectedTravel = 0, last = 0;
  for (int k = 1; k * M_PI / wd <= 10.0; ++k) {
    const double peak = exact(k * M_PI / wd);
    expectedTravel += std::abs(peak - last);
    last = peak;
  }
  expectedTravel += std::abs(exact(10.0) - last);
  EXPECT_NEAR(travel, expectedTravel, 1e-5 * A);  // turning points: quadratic within a step
}

// The mean angle over a held interval is the integral of the analytic response over it.
TEST(VaneActuator, HeldAngleIsTheMeanOverTheInterval) {
  const VaneActuatorOptions o = servo(1.5);  // overdamped: travel is exactly the distance moved
  const double A = -0.3, w = o.omegaN(), z = o.dampingRatio;
  const double r1 = -w * (z - std::sqrt(z * z - 1)), r2 = -w * (z + std::sqrt(z * z - 1));
  // a(t) = A (1 + (r2 e^(r1 t) - r1 e^(r2 t)) / (r1 - r2)); its integral over [0, T]:
  const double T = 2.0;
  const double integral =
      A * (T + (r2 / r1 * (std::exp(r1 * T) - 1) - r1 / r2 * (std::exp(r2 * T) - 1)) / (r1 - r2));
  double angle = 0, rate = 0, travel = 0, work = 0, limited = 0;
  const double mean = advanceVaneAxis(o, A, T, angle, rate, travel, work, limited);
  EXPECT_NEAR(mean, integral / T, 1e-7 * std::abs(A));  // the RK4 angle error
  EXPECT_NEAR(travel, std::abs(angle), 1e-15);
  EXPECT_NEAR(angle, A * (1 + (r2 * std::exp(r1 * T) - r1 * std::exp(r2 * T)) / (r1 - r2)),
              1e-9 * std::abs(A));
}

// At the torque limit without damping the axis accelerates uniformly: a = N tau_m t^2 / (2 J),
// the whole time counts as torque limited, and the work is the torque times the angle.
TEST(VaneActuator, TorqueLimitedPhaseIsUniformAcceleration) {
  VaneActuatorOptions o = servo(0.7);
  o.damping = 0.0;
  o.motorTorqueLimit = 0.01;  // 0.5 N m at the axis
  const double J = o.axisInertia(), tau = o.torqueLimit();
  double angle = 0, rate = 0, travel = 0, work = 0, limited = 0;
  const double T = 1.0;  // K_p * 1 rad >> tau for this whole time
  advanceVaneAxis(o, 1.0, T, angle, rate, travel, work, limited);
  EXPECT_NEAR(angle, 0.5 * tau / J * T * T, 1e-12);
  EXPECT_NEAR(rate, tau / J * T, 1e-12);
  EXPECT_NEAR(limited, T, 1e-12);
  EXPECT_NEAR(work, tau * angle, 1e-12);
  EXPECT_NEAR(work, 0.5 * J * rate * rate, 1e-12);  // = the kinetic energy gained
}

// The end stops: the angle never leaves [-90, 90] deg, and stops there at rest.
TEST(VaneActuator, AnglesStopAtTheGimbalRange) {
  VaneActuatorOptions o = servo(0.1);
  ActuationRecord rec;
  VaneAngleVector cmd = VaneAngleVector::Constant(89 * kDeg);
  VaneAngleVector held = VaneAngleVector::Zero();
  for (int k = 0; k < 20; ++k) {
    held = recordActuatedUpdate(rec, update(held, cmd, 0.5), o);
    EXPECT_LE(held.cwiseAbs().maxCoeff(), 0.5 * kPi);
    EXPECT_LE(rec.angle.cwiseAbs().maxCoeff(), 0.5 * kPi);
  }
  EXPECT_GT(rec.vanes[0].travel[0], 89 * kDeg);  // it overshot into the stop and came back
  EXPECT_GT(rec.vanes[0].work, 0.0);
}

TEST(VaneActuator, BadOptionsNameTheOptionAndTheRange) {
  auto expectMessage = [](VaneActuatorOptions o, const std::string& piece) {
    try {
      o.validate();
      ADD_FAILURE() << "no error for " << piece;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(piece), std::string::npos) << e.what();
    }
  };
  VaneActuatorOptions o;
  o.gearRatio = 0;
  expectMessage(o, "gearRatio = 0 is outside the valid range (0, ");
  o = {};
  o.bandwidthHz = NAN;
  expectMessage(o, "bandwidthHz = nan Hz");
  o = {};
  o.motorTorqueLimit = -1;
  expectMessage(o, "motorTorqueLimit = -1 N m");
  EXPECT_NO_THROW(VaneActuatorOptions{}.validate());
}

}  // namespace
}  // namespace sail
