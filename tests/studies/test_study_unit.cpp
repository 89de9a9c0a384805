// Unit tests of studies/: seeds, dispersion statistics against their distributions, study file
// validation, grid expansion and resolved run files (no simulation runs).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "sail/common/errors.h"
#include "sail/geometry/constants.h"
#include "sail/scenarios/scenario_config.h"
#include "sail/studies/study.h"

namespace fs = std::filesystem;
using namespace sail::study;

namespace {

using sail::kPi;

fs::path scratch(const std::string& name) {
  const fs::path p = fs::path(SAIL_BINARY_DIR) / "tests" / "scratch" / ("study_unit_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

void writeText(const fs::path& p, const std::string& s) { std::ofstream(p) << s; }

StudyFile studyFromText(const fs::path& dir, const std::string& body) {
  writeText(dir / "base.yaml",
            "name: base\nmodel: {file: model.h5, modes: 4}\ncontrollers: [attitude, av1, av2]\n"
            "attitude: {initial_euler_deg: [0, 0, 0], target_euler_deg: [60, -60, -45]}\n"
            "gains: {k: 5.0}\nsimulation: {duration_s: 100}\n");
  writeText(dir / "study.yaml", "scenario: base.yaml\n" + body);
  return loadStudy((dir / "study.yaml").string());
}

Dispersion scalar(Dispersion::Kind kind) {
  Dispersion d;
  d.key = "gains.k";
  d.kind = kind;
  d.dim = 1;
  return d;
}

constexpr int kN = 20000;

std::vector<double> drawMany(const Dispersion& d, double base = 0) {
  std::vector<double> x;
  for (int i = 0; i < kN; ++i) x.push_back(draw(d, deriveSeed(42, i), {base}).numbers.at(0));
  return x;
}

void meanStd(const std::vector<double>& x, double& m, double& s) {
  m = 0;
  for (double v : x) m += v;
  m /= x.size();
  s = 0;
  for (double v : x) s += (v - m) * (v - m);
  s = std::sqrt(s / (x.size() - 1));
}

}  // namespace

TEST(StudySeeds, DistinctDeterministicAndIndexDependent) {
  std::set<std::uint64_t> seen;
  for (int i = 0; i < 100000; ++i) seen.insert(deriveSeed(7, i));
  EXPECT_EQ(seen.size(), 100000u);
  EXPECT_EQ(deriveSeed(7, 12), deriveSeed(7, 12));
  EXPECT_NE(deriveSeed(7, 12), deriveSeed(8, 12));
  // The uniform stream: mean 1/2, variance 1/12 (tolerance: 5 standard errors).
  Random r(1);
  double m = 0, m2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    m += u, m2 += u * u;
  }
  m /= n, m2 /= n;
  EXPECT_NEAR(m, 0.5, 5 * std::sqrt(1.0 / 12 / n));
  EXPECT_NEAR(m2 - m * m, 1.0 / 12, 5 * std::sqrt(1.0 / 180 / n));
}

TEST(StudyDispersion, NormalMeanAndStd) {
  Dispersion d = scalar(Dispersion::Kind::Normal);
  d.mean.setConstant(3.0);
  d.stddev.setConstant(0.5);
  double m, s;
  meanStd(drawMany(d), m, s);
  // Standard error of the mean sigma/sqrt(n); of the std about sigma/sqrt(2n). 4 of each.
  EXPECT_NEAR(m, 3.0, 4 * 0.5 / std::sqrt(kN));
  EXPECT_NEAR(s, 0.5, 4 * 0.5 / std::sqrt(2.0 * kN));
}

TEST(StudyDispersion, RelativeNormalScalesTheBase) {
  Dispersion d = scalar(Dispersion::Kind::Normal);
  d.relative = true;
  d.mean.setConstant(1.0);
  d.stddev.setConstant(0.1);
  double m, s;
  meanStd(drawMany(d, 200.0), m, s);
  EXPECT_NEAR(m, 200.0, 4 * 20.0 / std::sqrt(kN));
  EXPECT_NEAR(s, 20.0, 4 * 20.0 / std::sqrt(2.0 * kN));
}

TEST(StudyDispersion, MeanFromBase) {
  Dispersion d = scalar(Dispersion::Kind::Normal);
  d.meanFromBase = true;
  d.stddev.setConstant(2.0);
  double m, s;
  meanStd(drawMany(d, -7.0), m, s);
  EXPECT_NEAR(m, -7.0, 4 * 2.0 / std::sqrt(kN));
}

TEST(StudyDispersion, UniformMomentsAndBounds) {
  Dispersion d = scalar(Dispersion::Kind::Uniform);
  d.low.setConstant(-1.0);
  d.high.setConstant(3.0);
  const auto x = drawMany(d);
  for (double v : x) {
    ASSERT_GE(v, -1.0);
    ASSERT_LT(v, 3.0);
  }
  double m, s;
  meanStd(x, m, s);
  const double sd = 4.0 / std::sqrt(12.0);
  EXPECT_NEAR(m, 1.0, 4 * sd / std::sqrt(kN));
  // Uniform: var(s^2) = (mu4 - sigma^4)/n with mu4 = 1.8 sigma^4 -> se(s) ~ sigma sqrt(0.8/n)/2.
  EXPECT_NEAR(s, sd, 4 * sd * std::sqrt(0.8 / kN) / 2);
}

TEST(StudyDispersion, TruncatedNormalBoundsAndAnalyticMean) {
  Dispersion d = scalar(Dispersion::Kind::TruncatedNormal);
  d.mean.setConstant(1.0);
  d.stddev.setConstant(1.0);
  d.low.setConstant(0.5);
  d.high.setConstant(4.0);
  const auto x = drawMany(d);
  for (double v : x) {
    ASSERT_GE(v, 0.5);
    ASSERT_LE(v, 4.0);
  }
  // Truncated normal on [a, b] (standardised alpha, beta): mean = mu + sigma (phi(a) - phi(b))/Z,
  // var = sigma^2 [1 + (a phi(a) - b phi(b))/Z - ((phi(a) - phi(b))/Z)^2].
  const double a = -0.5, b = 3.0;
  auto phi = [](double z) { return std::exp(-0.5 * z * z) / std::sqrt(2 * kPi); };
  auto Phi = [](double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); };
  const double Z = Phi(b) - Phi(a);
  const double mean = 1.0 + (phi(a) - phi(b)) / Z;
  const double var = 1 + (a * phi(a) - b * phi(b)) / Z - std::pow((phi(a) - phi(b)) / Z, 2);
  double m, s;
  meanStd(x, m, s);
  EXPECT_NEAR(m, mean, 4 * std::sqrt(var / kN));
  EXPECT_NEAR(s, std::sqrt(var),
              4 * std::sqrt(var) / std::sqrt(kN));  // loose: se(s) < sigma/sqrt(n)
}

TEST(StudyDispersion, ChoiceFrequencies) {
  Dispersion d = scalar(Dispersion::Kind::Choice);
  d.choices = {"a", "b", "c", "d"};
  std::map<std::string, int> count;
  for (int i = 0; i < kN; ++i) ++count[draw(d, deriveSeed(3, i), {}).text];
  ASSERT_EQ(count.size(), 4u);
  for (const auto& [k, c] : count)
    EXPECT_NEAR(double(c) / kN, 0.25, 4 * std::sqrt(0.25 * 0.75 / kN)) << k;
}

TEST(StudyDispersion, EulerRoundTrip) {
  const std::vector<Eigen::Vector3d> cases{Eigen::Vector3d(0.3, -0.2, 1.1),
                                           Eigen::Vector3d(60, -60, -45) * (kPi / 180)};
  for (const Eigen::Vector3d& e : cases) {
    const Eigen::Matrix3d R = rotationFromEuler123(e);
    EXPECT_LT((euler123FromRotation(R) - e).norm(), 1e-12);
    // R = Rx(a) Ry(b) Rz(c) (body-fixed x1-x2-x3, as SimTK::BodyRotationSequence).
    const Eigen::Matrix3d Rx = Eigen::AngleAxisd(e[0], Eigen::Vector3d::UnitX()).toRotationMatrix();
    const Eigen::Matrix3d Ry = Eigen::AngleAxisd(e[1], Eigen::Vector3d::UnitY()).toRotationMatrix();
    const Eigen::Matrix3d Rz = Eigen::AngleAxisd(e[2], Eigen::Vector3d::UnitZ()).toRotationMatrix();
    EXPECT_LT((R - Rx * Ry * Rz).norm(), 1e-12);
  }
}

TEST(StudyDispersion, RandomRotationHasTheGivenAngleAndIsotropicAxis) {
  Dispersion d;
  d.key = "attitude.target_euler_deg";
  d.kind = Dispersion::Kind::Rotation;
  d.vectorKind = Dispersion::VectorKind::Euler;
  d.angleDeg = 7.5;
  d.dim = 3;
  const std::vector<double> base{60, -60, -45};
  const Eigen::Matrix3d R0 = rotationFromEuler123(Eigen::Vector3d(60, -60, -45) * kPi / 180);
  Eigen::Vector3d axisSum = Eigen::Vector3d::Zero();
  const int n = 5000;
  for (int i = 0; i < n; ++i) {
    const Value v = draw(d, deriveSeed(11, i), base);
    ASSERT_EQ(v.numbers.size(), 3u);
    const Eigen::Matrix3d R =
        rotationFromEuler123(Eigen::Vector3d(v.numbers[0], v.numbers[1], v.numbers[2]) * kPi / 180);
    ASSERT_NEAR(rotationAngle(R0, R) * 180 / kPi, 7.5, 1e-9);
    const Eigen::AngleAxisd aa(R0.transpose() * R);
    axisSum += aa.axis();
  }
  // A uniform axis: each component has mean 0 and variance 1/3.
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(axisSum[k] / n, 0.0, 4 * std::sqrt(1.0 / 3 / n));
}

TEST(StudyDispersion, DirectionTiltHasTheGivenAngle) {
  Dispersion d;
  d.key = "sun.direction_I";
  d.kind = Dispersion::Kind::Rotation;
  d.vectorKind = Dispersion::VectorKind::Direction;
  d.angleDeg = 2.0;
  d.dim = 3;
  const Eigen::Vector3d n0 = Eigen::Vector3d(0.2, -0.3, 1).normalized();
  Eigen::Vector3d perpSum = Eigen::Vector3d::Zero();
  const int n = 5000;
  for (int i = 0; i < n; ++i) {
    const Value v = draw(d, deriveSeed(5, i), {0.2, -0.3, 1});
    const Eigen::Vector3d r(v.numbers[0], v.numbers[1], v.numbers[2]);
    ASSERT_NEAR(r.norm(), 1.0, 1e-12);
    ASSERT_NEAR(std::acos(std::min(1.0, r.dot(n0))) * 180 / kPi, 2.0, 1e-7);
    perpSum += (r - r.dot(n0) * n0).normalized();
  }
  EXPECT_LT(perpSum.norm() / n, 4 * std::sqrt(0.5 / n) * std::sqrt(2.0));
}

TEST(StudyDispersion, EachKeyHasItsOwnStream) {
  Dispersion a = scalar(Dispersion::Kind::Normal), b = a;
  a.stddev.setConstant(1), b.stddev.setConstant(1);
  b.key = "gains.k_prime";
  EXPECT_NE(draw(a, 99, {0}).numbers[0], draw(b, 99, {0}).numbers[0]);
  EXPECT_EQ(draw(a, 99, {0}).numbers[0], draw(a, 99, {0}).numbers[0]);
}

TEST(StudyStats, PercentilesAndMoments) {
  std::vector<double> x;
  for (int i = 0; i <= 100; ++i) x.push_back(i);
  const Stats s = computeStats(x);
  EXPECT_EQ(s.n, 101);
  EXPECT_DOUBLE_EQ(s.mean, 50);
  EXPECT_DOUBLE_EQ(s.p5, 5);
  EXPECT_DOUBLE_EQ(s.p50, 50);
  EXPECT_DOUBLE_EQ(s.p95, 95);
  EXPECT_NEAR(s.std, std::sqrt(101.0 * 102 / 12 * 100 / 100), 1e-9);  // (n^2-1)/12 * n/(n-1), n=101
}

TEST(StudyFileTest, RejectsBadInputNamingKeyAndValue) {
  const fs::path d = scratch("bad_input");
  auto err = [&](const std::string& body) {
    try {
      studyFromText(d, body);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(err("monte_carlo: {runs: 0}\n").find("monte_carlo.runs"), std::string::npos);
  EXPECT_NE(err("monte_carlo: {runs: 0}\n").find("[1, "), std::string::npos);
  EXPECT_NE(err("grdi: {}\n").find("grdi"), std::string::npos);
  const std::string bad =
      err("monte_carlo: {runs: 2, dispersions: {gains.k: {dist: gauss, std: 1}}}\n");
  EXPECT_NE(bad.find("gauss"), std::string::npos) << bad;
  EXPECT_NE(bad.find("study.yaml"), std::string::npos) << bad;
  EXPECT_NE(
      err("monte_carlo: {runs: 2, dispersions: {gains.k: {dist: uniform, low: 2, high: 1}}}\n")
          .find("exceeds high"),
      std::string::npos);
  // Values are printed as given (%.10g), not as std::to_string's "0.000000".
  const std::string tiny =
      err("monte_carlo: {runs: 2, dispersions: {gains.k: {dist: uniform, low: 2e-300, high: "
          "1e-300}}}\n");
  EXPECT_NE(tiny.find("low 2e-300 exceeds high 1e-300"), std::string::npos) << tiny;
  const std::string negStd = err(
      "monte_carlo: {runs: 2, dispersions: {gains.k: {dist: normal, mean: 1, std: -1e-300}}}\n");
  EXPECT_NE(negStd.find("value -1e-300 must be >= 0"), std::string::npos) << negStd;
  EXPECT_NE(err("monte_carlo: {runs: 2, dispersions: {gains.k: {dist: rotation, angle_deg: 3}}}\n")
                .find("rotation"),
            std::string::npos);
  EXPECT_NE(err("keep: some\n").find("keep"), std::string::npos);
  EXPECT_NE(err("monte_carlo: {runs: 2, dispersions: {gains.k: {dist: truncated_normal, mean: 0, "
                "std: 1, low: 10, high: 11}}}\n")
                .find("probability"),
            std::string::npos);
}

TEST(StudyPlanTest, GridExpansionCountsAndPairing) {
  const fs::path d = scratch("grid");
  const StudyFile s = studyFromText(
      d,
      "grid:\n  gains.k: [4, 5, 6]\n  control.rate_hz: [1, 2]\nmonte_carlo:\n  runs: 5\n  seed: 3\n"
      "  dispersions:\n    attitude.initial_euler_deg: {dist: rotation, angle_deg: 4}\n");
  const Plan p = preparePlan(s, (d / "out").string());
  // The base lists 3 controllers: an implicit first grid axis. 3 x 3 x 2 grid points x 5 samples.
  EXPECT_EQ(p.gridPoints, 18);
  EXPECT_EQ(p.samples, 5);
  ASSERT_EQ(p.runs.size(), 90u);
  EXPECT_EQ(p.gridKeys, (std::vector<std::string>{"controllers", "gains.k", "control.rate_hz"}));
  std::map<std::string, int> combos;
  for (const auto& r : p.runs) {
    ASSERT_EQ(r.values.size(), 4u);
    ++combos[r.values[0].second.yaml() + "|" + r.values[1].second.yaml() + "|" +
             r.values[2].second.yaml()];
    EXPECT_TRUE(r.invalid.empty()) << r.invalid;
    // Paired: sample m has the same seed and draws at every grid point.
    const PlannedRun& first = p.runs[r.sample];
    EXPECT_EQ(r.seed, first.seed);
    EXPECT_EQ(r.values[3].second.numbers, first.values[3].second.numbers);
    // The resolved scenario is valid and holds the run's values.
    const sail::ScenarioConfig c = sail::loadScenario(r.dir + "/scenario.yaml");
    ASSERT_EQ(c.controllers.size(), 1u);
    EXPECT_EQ(sail::toString(c.controllers[0]), r.values[0].second.yaml());
    EXPECT_DOUBLE_EQ(c.k, r.values[1].second.numbers[0]);
    EXPECT_DOUBLE_EQ(c.controlRateHz, r.values[2].second.numbers[0]);
    EXPECT_EQ(c.sensors.seed, r.seed);
    EXPECT_FALSE(c.writeStates);
  }
  EXPECT_EQ(combos.size(), 18u);
  for (const auto& [k, n] : combos) EXPECT_EQ(n, 5) << k;
  // Seeds differ between samples.
  std::set<std::uint64_t> seeds;
  for (int m = 0; m < 5; ++m) seeds.insert(p.runs[m].seed);
  EXPECT_EQ(seeds.size(), 5u);
  // plan.json round trip.
  const Plan q = readPlan((d / "out").string());
  ASSERT_EQ(q.runs.size(), p.runs.size());
  EXPECT_EQ(q.runs[37].seed, p.runs[37].seed);
  EXPECT_EQ(q.runs[37].values[3].second.numbers, p.runs[37].values[3].second.numbers);
}

TEST(StudyPlanTest, UnpairedSeedsFollowTheRunIndex) {
  const fs::path d = scratch("unpaired");
  const StudyFile s = studyFromText(
      d, "grid: {controllers: [av1, av2]}\nmonte_carlo: {runs: 3, seed: 9, paired: false}\n");
  const Plan p = preparePlan(s, (d / "out").string());
  ASSERT_EQ(p.runs.size(), 6u);
  for (const auto& r : p.runs) EXPECT_EQ(r.seed, deriveSeed(9, r.index));
}

TEST(StudyPlanTest, ChangedStudyFileIsRefused) {
  const fs::path d = scratch("changed");
  const StudyFile s = studyFromText(d, "monte_carlo: {runs: 2, seed: 1}\n");
  preparePlan(s, (d / "out").string());
  EXPECT_NO_THROW(preparePlan(loadStudy((d / "study.yaml").string()), (d / "out").string()));
  // Comments and layout do not count: the fingerprint hashes the canonical YAML.
  writeText(d / "study.yaml",
            "# a comment\nscenario: base.yaml\nmonte_carlo:\n  runs: 2\n  seed: 1\n");
  EXPECT_NO_THROW(preparePlan(loadStudy((d / "study.yaml").string()), (d / "out").string()));
  // A changed base scenario is refused too.
  const std::string base = [&] {
    std::ifstream in(d / "base.yaml");
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }();
  writeText(d / "base.yaml", base + "control: {rate_hz: 2}\n");
  EXPECT_THROW(preparePlan(loadStudy((d / "study.yaml").string()), (d / "out").string()),
               sail::InputError);  // the user must choose another --out
  writeText(d / "base.yaml", base);
  writeText(d / "study.yaml", "scenario: base.yaml\nmonte_carlo: {runs: 3, seed: 1}\n");
  try {
    preparePlan(loadStudy((d / "study.yaml").string()), (d / "out").string());
    FAIL() << "a changed study file was accepted";
  } catch (const sail::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("different study"), std::string::npos) << e.what();
  }
}

TEST(StudyPlanTest, InvalidDispersedValueNamesRunAndValue) {
  const fs::path d = scratch("invalid");
  // gains.k must be >= 0: a normal around 0 makes about half the runs invalid.
  const StudyFile s = studyFromText(d,
                                    "grid: {controllers: [av1]}\nmonte_carlo: {runs: 40, seed: 2, "
                                    "dispersions: {gains.k: {dist: normal, mean: 0, std: 1}}}\n");
  const Plan p = preparePlan(s, (d / "out").string());
  int invalid = 0;
  for (const auto& r : p.runs) {
    const double k = r.values.at(1).second.numbers.at(0);
    if (k < 0) {
      ++invalid;
      EXPECT_NE(r.invalid.find("run " + std::to_string(r.index)), std::string::npos) << r.invalid;
      EXPECT_NE(r.invalid.find("gains.k = " + r.values[1].second.yaml()), std::string::npos)
          << r.invalid;
    } else {
      EXPECT_TRUE(r.invalid.empty()) << r.invalid;
    }
  }
  EXPECT_GT(invalid, 5);
  EXPECT_LT(invalid, 35);
}

// Fault dispersions (issue 25 item 2): faults.<i>.<field> sets that field of entry i of the
// faults list given in set:, each run's resolved scenario holds the drawn vane, time and angles
// (the two angles drawn independently), and a dispersion without such an entry is refused.
TEST(StudyPlanTest, FaultFieldsAreDispersed) {
  const fs::path d = scratch("faults");
  const StudyFile s = studyFromText(
      d,
      "set: {faults: [{kind: stuck_at, vane: 1, time_s: 10, angles_deg: [0, 0]}]}\n"
      "grid: {controllers: [av1]}\nmonte_carlo:\n  runs: 40\n  seed: 7\n  dispersions:\n"
      "    faults.0.vane: {dist: choice, values: [1, 2, 3, 4]}\n"
      "    faults.0.time_s: {dist: uniform, low: 5, high: 95}\n"
      "    faults.0.angles_deg: {dist: uniform, low: -60, high: 60}\n");
  const Plan p = preparePlan(s, (d / "out").string());
  ASSERT_EQ(p.runs.size(), 40u);
  std::set<int> vanes;
  for (const auto& r : p.runs) {
    ASSERT_TRUE(r.invalid.empty()) << r.invalid;
    const sail::ScenarioConfig c = sail::loadScenario(r.dir + "/scenario.yaml");
    ASSERT_EQ(c.faults.size(), 1u);
    const sail::FaultSpec& f = c.faults[0];
    std::map<std::string, Value> v;
    for (const auto& [k, x] : r.values) v[k] = x;
    EXPECT_EQ(f.kind, sail::FaultKind::StuckAt);
    EXPECT_EQ(f.vane, std::stoi(v.at("faults.0.vane").text));
    EXPECT_DOUBLE_EQ(f.time, v.at("faults.0.time_s").numbers.at(0));
    const std::vector<double>& a = v.at("faults.0.angles_deg").numbers;
    ASSERT_EQ(a.size(), 2u);
    EXPECT_DOUBLE_EQ(f.angles[0] * sail::kRadToDeg, a[0]);
    EXPECT_DOUBLE_EQ(f.angles[1] * sail::kRadToDeg, a[1]);
    EXPECT_NE(f.angles[0], f.angles[1]);
    EXPECT_GE(f.time, 5.0);
    EXPECT_LE(f.time, 95.0);
    vanes.insert(f.vane);
  }
  EXPECT_EQ(vanes.size(), 4u);
  const fs::path e = scratch("faults_missing");
  try {
    preparePlan(studyFromText(e,
                              "monte_carlo: {runs: 2, dispersions: {faults.0.time_s: "
                              "{dist: uniform, low: 5, high: 95}}}\n"),
                (e / "out").string());
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& ex) {
    EXPECT_NE(std::string(ex.what()).find("faults.0.time_s': disperses a field of faults[0]"),
              std::string::npos)
        << ex.what();
  }
}
