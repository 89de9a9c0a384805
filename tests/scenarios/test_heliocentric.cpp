// Heliocentric runs (orbit.*, steering.*; docs/mission.md) on the real paper sail (the 30-mode
// model of the scenarios.export_model fixture): Kepler motion conserves energy and angular
// momentum, a sail facing the Sun moves as a body of reduced gravity mu (1 - beta), the steering
// law's command is the attitude the sail starts on, and bad orbit input is refused.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "sail/common/errors.h"
#include "sail/mission/orbit.h"
#include "sail/modal_model/modal_model.h"
#include "sail/scenarios/heliocentric.h"
#include "sail/scenarios/scenario_config.h"
#include "sail/scenarios/simulation.h"
#include "sail_test_scratch.h"

namespace {

using sail::mission::CartesianState;
using sail::mission::kAu;
constexpr double kMu = 1.32712440018e20;
constexpr double kDeg = 3.14159265358979323846 / 180;

const std::string kModel = std::string(SAIL_BINARY_DIR) + "/tests/scenario_paper_30.h5";

sail::ScenarioConfig config(const std::string& extra, int modes = 8) {
  return sail::parseScenario(
      "name: helio\nmodel: {file: " + kModel + ", modes: " + std::to_string(modes) + "}\n" + extra,
      "helio.yaml", ".");
}

Eigen::Vector3d toEigen(const SimTK::Vec3& v) { return {v[0], v[1], v[2]}; }

CartesianState orbitOf(const sail::Simulation& sim) {
  const SimTK::State& s = sim.getState();
  sim.getSystem().realize(s, SimTK::Stage::Velocity);
  return {toEigen(sim.getBody().getBodyOriginLocation(s)),
          toEigen(sim.getBody().getBodyOriginVelocity(s))};
}

}  // namespace

// Invariant: with no Sun pressure the CM follows a Kepler orbit; over 10 orbits of an inclined
// ellipse (e = 0.3) the specific energy and angular momentum stay within 1e-10 (relative) of
// their initial values, and the total mechanical energy (the sail's own plus -mu m / r of
// SunGravity) is conserved to the same level. Simbody's error control is absolute for the
// translation (1 m, 1 m/s units), so accuracy 1e-3 is 1 mm per step on a 4.5e10 m orbit;
// tighter values fall under the round-off of the position itself (docs/mission.md).
TEST(Heliocentric, KeplerOrbitConservesEnergyAndAngularMomentum) {
  const auto c = config(
      "controllers: [none]\nsun: {pressure_Pa: 0}\n"
      "orbit: {a_AU: 0.3, e: 0.3, i_deg: 10, raan_deg: 20, argp_deg: 30, nu_deg: 40}\n"
      "simulation: {accuracy: 1.0e-3, integrator: rk_merson}\n",
      0);
  const sail::ModalModel model = sail::readModalModel(kModel);
  sail::Simulation sim(c, model, "none", kModel);
  sim.initialize();
  const CartesianState s0 = orbitOf(sim);
  const double e0 = sail::mission::specificEnergy(s0, kMu);
  const Eigen::Vector3d h0 = s0.r.cross(s0.v);
  const double E0 = sim.getSystem().calcEnergy(sim.getState());
  const double period = 2 * sail::kPi * std::sqrt(std::pow(0.3 * kAu, 3) / kMu);
  ASSERT_EQ(sim.advanceTo(10 * period), sail::RunStatus::Completed);
  const CartesianState s1 = orbitOf(sim);
  EXPECT_NEAR(sail::mission::specificEnergy(s1, kMu) / e0, 1.0, 1e-10);
  EXPECT_LT((s1.r.cross(s1.v) - h0).norm() / h0.norm(), 1e-10);
  EXPECT_NEAR(sim.getSystem().calcEnergy(sim.getState()) / E0, 1.0, 1e-10);
  // After whole periods the sail is back where it started (to the integrator's phase error).
  EXPECT_LT((s1.r - s0.r).norm() / s0.r.norm(), 1e-6);
}

// Closed form: a sail facing the Sun (cone 0, vanes at 0, no controller) feels F = beta mu m /
// r^2 radially outward, so it moves as a body of gravity mu (1 - beta): started at the circular
// speed of mu (1 - beta) it keeps its distance; started at the Kepler speed it drifts outward.
// Over one day the first distance changes by < 2e-9 (relative; the sail's fixed attitude turns
// 1 deg off the Sun line), the second by > 1e-7.
TEST(Heliocentric, SailFacingTheSunMovesWithReducedGravity) {
  const sail::ModalModel model = sail::readModalModel(kModel);
  const std::string common = "controllers: [none]\nsimulation: {integrator: rk_merson}\n";
  // beta from the sail's SRP force at 1 AU, facing the Sun (+x: the Sun at -x of the sail).
  const auto probe = config(common + "orbit: {position_m: [" + std::to_string(kAu) +
                            ", 0, 0], velocity_m_s: [0, 29780, 0]}\n"
                            "attitude: {initial_euler_deg: [0, -90, 0]}\n");
  sail::Simulation p(probe, model, "none", kModel);
  p.initialize();
  p.getSystem().realize(p.getState(), SimTK::Stage::Acceleration);
  const sail::SailOutputs o = p.getSail().calcOutputs(p.getState());
  const Eigen::Vector3d s_I = p.getSail().getOptions().sun.calcSunDirection_I(0, o.p_IB_I);
  ASSERT_NEAR((s_I - Eigen::Vector3d(-1, 0, 0)).norm(), 0, 1e-15);
  const Eigen::Vector3d F_I = sail::calcRotationFromQuaternion(o.q_IB) * o.force_B;
  const double m = model->mass;
  const double beta = F_I[0] * kAu * kAu / (kMu * m);
  ASSERT_GT(beta, 0.0);
  EXPECT_LT(std::abs(F_I[1]) + std::abs(F_I[2]), 1e-9 * F_I[0]);  // along r: no side force
  auto drift = [&](double v) {
    const auto c = config(common + "orbit: {position_m: [" + std::to_string(kAu) +
                          ", 0, 0], velocity_m_s: [0, " + std::to_string(v) + ", 0]}\n" +
                          "attitude: {initial_euler_deg: [0, -90, 0]}\n");
    sail::Simulation sim(c, model, "none", kModel);
    sim.initialize();
    EXPECT_EQ(sim.advanceTo(86400), sail::RunStatus::Completed);
    return orbitOf(sim).r.norm() / kAu - 1;
  };
  const double reduced = drift(std::sqrt(kMu * (1 - beta) / kAu));
  const double kepler = drift(std::sqrt(kMu / kAu));
  EXPECT_LT(std::abs(reduced), 2e-9) << "beta " << beta;
  EXPECT_GT(kepler, 1e-7) << "beta " << beta;
}

// The attitude of a sail normal has B z = -n and gives back the cone and clock angles; the
// locally optimal law on a circular orbit is the closed form tan(cone) = 1/sqrt(2) (maximum of
// cos^2 a sin a), tilted towards the direction of motion (clock 90 deg).
TEST(Heliocentric, SteeringLawsAndTheirAttitudes) {
  const CartesianState s{{0.8 * kAu, 0.6 * kAu, 0.1 * kAu},
                         {-17000.0, 24000.0, 900.0}};  // an inclined, nearly circular orbit
  for (double cone : {0.0, 20.0, 35.0, 60.0, 89.0})
    for (double clock : {-150.0, -90.0, 0.0, 45.0, 90.0, 170.0}) {
      const Eigen::Vector3d n =
          sail::mission::sailNormalFromConeClock(s, cone * kDeg, clock * kDeg);
      const Eigen::Vector4d q = sail::attitudeForSailNormal(n, s);
      const Eigen::Matrix3d R = sail::calcRotationFromQuaternion(q);
      EXPECT_NEAR((R.col(2) + n).norm(), 0, 1e-12);
      const Eigen::Vector2d cc = sail::coneClockOf(-R.col(2), s);
      EXPECT_NEAR(cc[0], cone * kDeg, 1e-9);
      if (cone > 0) EXPECT_NEAR(std::remainder(cc[1] - clock * kDeg, 2 * sail::kPi), 0, 1e-9);
    }
  sail::SteeringConfig st;
  st.law = sail::SteeringLawType::LocallyOptimal;
  const double r = kAu, v = std::sqrt(kMu / r);
  const CartesianState circular{{r, 0, 0}, {0, v, 0}};
  const Eigen::Vector2d cc = sail::coneClockOf(sail::steeringNormal_I(st, 0, circular), circular);
  EXPECT_NEAR(cc[0], std::atan(1 / std::sqrt(2.0)), 1e-9);
  EXPECT_NEAR(cc[1], sail::kPi / 2, 1e-9);
}

// A run with steering starts on the command: the time series' first cone and clock angles are
// the fixed law's, and the attitude error to the command is zero at t = 0 (av1, 60 s at 1 Hz).
TEST(Heliocentric, RunStartsOnTheSteeringCommand) {
  const auto c = config(
      "controllers: [av1]\ncontrol: {rate_hz: 1}\norbit: {a_AU: 1.2, e: 0.1, nu_deg: 30}\n"
      "steering: {law: fixed, cone_deg: 35, clock_deg: 80}\n");
  const sail::ModalModel model = sail::readModalModel(kModel);
  sail::Simulation sim(c, model, "av1", kModel);
  sim.initialize();
  const CartesianState s0 = orbitOf(sim);
  const SimTK::Rotation R = sim.getBody().getBodyRotation(sim.getState());
  const Eigen::Vector3d n(-R[0][2], -R[1][2], -R[2][2]);
  const Eigen::Vector2d cc = sail::coneClockOf(n, s0);
  EXPECT_NEAR(cc[0], 35 * kDeg, 1e-9);
  EXPECT_NEAR(cc[1], 80 * kDeg, 1e-9);
  ASSERT_EQ(sim.advanceTo(60), sail::RunStatus::Completed);
  EXPECT_LT(orbitOf(sim).r.norm(), 1.2 * 1.1 * kAu);
}

// Bad orbit and steering input: clear errors naming the key.
TEST(Heliocentric, BadOrbitInputIsRefused) {
  auto refused = [](const std::string& yaml, const std::string& key) {
    try {
      config(yaml);
      ADD_FAILURE() << "accepted: " << yaml;
    } catch (const sail::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  refused("orbit: {a_AU: 1, e: 1.0}\n", "orbit.e");
  refused("orbit: {a_AU: -1}\n", "orbit.a_AU");
  refused("orbit: {position_m: [0, 0, 0], velocity_m_s: [0, 1, 0]}\n", "orbit.position_m");
  refused("orbit: {position_m: [1.0e11, 0, 0]}\n", "orbit.velocity_m_s");
  refused("orbit: {a_AU: 1, position_m: [1.0e11, 0, 0], velocity_m_s: [0, 1, 0]}\n", "orbit");
  refused("orbit: {a_AU: 1}\nsun: {direction_I: [0, 0, 1]}\n", "sun.direction_I");
  refused("steering: {law: fixed}\n", "steering");
  refused("orbit: {a_AU: 1}\nsteering: {law: fixd}\n", "steering.law");
  refused("orbit: {a_AU: 1}\nsteering: {law: table}\n", "steering.table");
  refused("orbit: {a_AU: 1}\nsteering: {law: fixed}\nattitude: {target_euler_deg: [0, 0, 0]}\n",
          "attitude.target_euler_deg");
  const std::string table = (sail::test::makeScratchDir() / "profile.csv").string();
  std::ofstream(table) << "time_s,cone_deg\n0,10\n100,20\n100,30\n";
  refused("orbit: {a_AU: 1}\nsteering: {law: table, table: " + table + "}\n", "must increase");
}
