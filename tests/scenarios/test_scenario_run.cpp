// End-to-end scenario runs on the real paper sail (model exported by the ctest fixture
// scenarios.export_model): outputs complete and parseable, overrides, the first control
// interval against a hand calculation, and an interrupted run.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "sail/controllers/control.h"
#include "sail/geometry/constants.h"
#include "sail/modal_model/modal_model.h"
#include "sail/render/state_history.h"
#include "sail/scenarios/scenario_config.h"
#include "sail/scenarios/scenario_runner.h"
#include "sail_test_scratch.h"

namespace fs = std::filesystem;

namespace {

const std::string kModel = std::string(SAIL_BINARY_DIR) + "/tests/scenario_paper_30.h5";

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  int col(const std::string& name) const {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
};

Csv readCsv(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  Csv csv;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::string cell;
    std::vector<std::string> cells;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    if (csv.header.empty()) {
      csv.header = cells;
      continue;
    }
    EXPECT_EQ(cells.size(), csv.header.size()) << path << ": ragged row " << line;
    std::vector<double> row;
    for (const auto& c : cells) {
      size_t used = 0;
      row.push_back(std::stod(c, &used));
      EXPECT_EQ(used, c.size()) << "not a number: " << c;
    }
    csv.rows.push_back(row);
  }
  return csv;
}

nlohmann::json readJson(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  return nlohmann::json::parse(in);
}

// The test's own folder, unique per test and per process (sail_test_scratch.h).
fs::path scratch(const std::string& name) { return sail::test::makeScratchDir(name); }

// R_IB = R1(theta1) R2(theta2) R3(theta3), body-fixed x1-x2-x3 angles in degrees.
Eigen::Matrix3d rotationFromEuler123Deg(const Eigen::Vector3d& deg) {
  const Eigen::Vector3d r = deg * sail::kPi / 180;
  return (Eigen::AngleAxisd(r[0], Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(r[1], Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(r[2], Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

// Rotation angle of R [deg]: atan2 of the sine (skew part) and the cosine (trace), well
// conditioned at small and large angles alike.
double principalAngleDeg(const Eigen::Matrix3d& R) {
  const Eigen::Vector3d w(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  return std::atan2(0.5 * w.norm(), 0.5 * (R.trace() - 1)) * 180 / sail::kPi;
}

std::string scenarioText(const std::string& extra) {
  return "name: test\nmodel: {file: " + kModel + ", modes: 30}\n" + extra;
}

}  // namespace

TEST(ScenarioRun, OutputsAreCompleteAndParseable) {
  const fs::path out = scratch("complete");
  const auto c = sail::parseScenario(
      scenarioText("controllers: [attitude, av2]\nsimulation: {duration_s: 20}\n"
                   "output: {interval_s: 0.5, plots: false}\n"),
      "complete.yaml", ".");
  const auto results = sail::runScenario(c, out.string());
  ASSERT_EQ(results.size(), 2u);
  for (const auto& r : results) {
    SCOPED_TRACE(r.controller);
    EXPECT_EQ(r.status, sail::RunStatus::Completed) << r.reason;
    const fs::path dir = out / r.controller;
    const Csv csv = readCsv((dir / "timeseries.csv").string());
    ASSERT_EQ(csv.rows.size(), 41u);  // t = 0, 0.5, ..., 20
    EXPECT_NEAR(csv.rows.back()[0], 20.0, 1e-9);
    EXPECT_FALSE(fs::exists(dir / "timeseries.csv.partial"));
    for (const char* name :
         {"alpha1_v1_deg", "alpha2_v4_deg", "hub_vel_e3_m_s", "hub_disp_e1_m", "omega1_deg_s",
          "euler3_deg", "b1_vel_e3_m_s", "b1_disp_e3_m", "s1_vel_e3_m_s", "s1_disp_e3_m",
          "z_cmd8_N", "z_ach8_N", "E_strain_J", "att_error_deg"})
      csv.col(name);
    const auto j = readJson((dir / "summary.json").string());
    for (const char* key : {"controller", "modes", "sim_time_s", "wall_time_s",
                            "final_attitude_error_deg", "settling_time_s", "peak_vane_rate_deg_s",
                            "residual_vibration", "energy_drift_rel", "status"})
      EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_EQ(j["controller"], r.controller);
    EXPECT_EQ(j["modes"], 30);
    EXPECT_DOUBLE_EQ(j["sim_time_s"].get<double>(), 20.0);
    EXPECT_TRUE(j["residual_vibration"].contains("b1_tip_velocity_rms_m_s"));
    EXPECT_TRUE(j["residual_vibration"].contains("s1_velocity_rms_m_s"));
    // The principal error, recomputed by hand from the Euler columns and the scenario's
    // target (rotation matrices, not the code's quaternion functions), equals the
    // att_error_deg column on every row and the summary's final value.
    const Eigen::Matrix3d R_d = rotationFromEuler123Deg(c.targetEuler * 180 / sail::kPi);
    for (std::size_t k = 0; k < csv.rows.size(); ++k) {
      const auto& row = csv.rows[k];
      const Eigen::Matrix3d R = rotationFromEuler123Deg(Eigen::Vector3d(
          row[csv.col("euler1_deg")], row[csv.col("euler2_deg")], row[csv.col("euler3_deg")]));
      const double err = principalAngleDeg(R_d.transpose() * R);
      EXPECT_NEAR(row[csv.col("att_error_deg")], err, 1e-5) << "row " << k;
      if (k + 1 == csv.rows.size()) {
        EXPECT_NEAR(j["final_attitude_error_deg"].get<double>(), err, 1e-5);
      }
    }
    // The run starts at rest at the identity and the target is (60, -60, -45) deg away.
    EXPECT_NEAR(csv.rows.front()[csv.col("att_error_deg")], principalAngleDeg(R_d.transpose()),
                1e-5);
    // The vanes moved (the controller acted) and the peak rate is positive.
    EXPECT_GT(j["peak_vane_rate_deg_s"].get<double>(), 0.0);
    const sail::StateHistory h = sail::readStateHistory((dir / "states.h5").string());
    EXPECT_EQ(h.numRows(), 41);
    EXPECT_EQ(h.info.modes, 30);
    EXPECT_EQ(h.info.controller, r.controller);
    // states.h5 and the CSV agree on the vane angles.
    EXPECT_NEAR(h.alpha(40, 0) * 180 / sail::kPi, csv.rows[40][csv.col("alpha1_v1_deg")], 1e-6);
  }
}

// The first hold interval: from rest at the start attitude, the body's angular acceleration is
// J^-1 T with T the torque of the vane forces (and membrane SRP) about the CM. Recompute T by
// hand from the vane angles the run recorded, the ideal-reflector formula of docs/theory.md section
// 6, the boom-tip positions and K frames, and compare with omega(dt)/dt of the simulation.
TEST(ScenarioRun, FirstControlIntervalMatchesHandCalculation) {
  const fs::path out = scratch("first_interval");
  // Sample at mid-period: the t = 0 row may precede the controller's first update, while the
  // row at t = 0.05 s shows the angles held over the whole first period [0, 0.1) s.
  const double dt = 0.05;
  const auto c = sail::parseScenario(
      scenarioText("controllers: [attitude]\nsimulation: {duration_s: 0.05, accuracy: 1.0e-10}\n"
                   "output: {interval_s: 0.05, plots: false, states: false}\n"),
      "first.yaml", ".");
  const auto results = sail::runScenario(c, out.string());
  ASSERT_EQ(results.at(0).status, sail::RunStatus::Completed) << results.at(0).reason;
  const Csv csv = readCsv((out / "attitude" / "timeseries.csv").string());
  ASSERT_EQ(csv.rows.size(), 2u);
  const auto& r1 = csv.rows[1];

  const sail::ModalModel model = sail::readModalModel(kModel);
  const double P = sail::kSolarPressure1AU, Av = model->vane_area;
  const Eigen::Vector3d s_B(0, 0, 1);  // Sun along the initial normal, body not yet turned
  Eigen::Vector3d T_B = Eigen::Vector3d::Zero();
  for (int i = 0; i < 4; ++i) {
    const double a1 = r1[csv.col("alpha1_v" + std::to_string(i + 1) + "_deg")] * sail::kPi / 180;
    const double a2 = r1[csv.col("alpha2_v" + std::to_string(i + 1) + "_deg")] * sail::kPi / 180;
    // K_i: x outward along boom i, z = B z, y = z x x (docs/theory.md section 3).
    const double ang = sail::kPi / 2 * i;
    const Eigen::Vector3d x(std::cos(ang), std::sin(ang), 0), z(0, 0, 1);
    Eigen::Matrix3d R_BK;
    R_BK << x, z.cross(x), z;
    const Eigen::Vector3d n_K(std::sin(a2), -std::sin(a1) * std::cos(a2),
                              std::cos(a1) * std::cos(a2));
    const Eigen::Vector3d s_K = R_BK.transpose() * s_B;
    const double sn = s_K.dot(n_K);
    const Eigen::Vector3d f_B = R_BK * (-2 * P * Av * sn * std::abs(sn) * n_K);
    T_B += Eigen::Vector3d(model->p_tip_B.row(i).transpose()).cross(f_B);
  }
  // Membrane SRP (linear model t = -P (s.n) n, n = B z): torque = first moment x t.
  T_B += model->area_first_moment.cross(Eigen::Vector3d(0, 0, -P));
  const Eigen::Vector3d wdot = model->inertia.ldlt().solve(T_B);
  ASSERT_GT(wdot.norm(), 1e-9);  // the controller does push
  for (int k = 0; k < 3; ++k) {
    const double w1 = r1[csv.col("omega" + std::to_string(k + 1) + "_deg_s")] * sail::kPi / 180;
    // Constant torque over the interval; gyroscopic terms are O(w^2) ~ 1e-14 here.
    EXPECT_NEAR(w1 / dt, wdot[k], 1e-6 * wdot.norm() + 1e-15) << "axis " << k + 1;
  }
}

TEST(ScenarioRun, OverridesReachTheRun) {
  const fs::path out = scratch("overrides");
  const fs::path file = out / "s.yaml";
  std::ofstream(file) << scenarioText("controllers: [av1]\noutput: {plots: false}\n");
  const std::string cmd = std::string(SAIL_BINARY_DIR) + "/bin/sail_run " + file.string() +
                          " --out " + (out / "run").string() +
                          " --duration 3 --set output.interval_s=0.25 --set gains.k=2 > " +
                          (out / "log.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const auto j = readJson((out / "run" / "av1" / "summary.json").string());
  EXPECT_DOUBLE_EQ(j["sim_time_s"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(j["gains"]["k_N_m"].get<double>(), 2.0);
  EXPECT_EQ(readCsv((out / "run" / "av1" / "timeseries.csv").string()).rows.size(), 13u);
  // A bad override is refused before anything runs, with exit code 2.
  const std::string bad = std::string(SAIL_BINARY_DIR) + "/bin/sail_run " + file.string() +
                          " --out " + (out / "bad").string() + " --set gains.kk=1 > /dev/null 2>&1";
  EXPECT_EQ(WEXITSTATUS(std::system(bad.c_str())), 2);
  EXPECT_FALSE(fs::exists(out / "bad"));
}

TEST(ScenarioRun, InterruptedRunLeavesValidFiles) {
  const fs::path out = scratch("interrupt");
  const fs::path file = out / "s.yaml";
  std::ofstream(file) << scenarioText(
      "controllers: [attitude, av1]\nsimulation: {duration_s: 1.0e6}\noutput: {plots: false}\n");
  // SIGINT after 4 s of wall time, in the middle of the first (endless) run.
  const std::string cmd = "timeout --preserve-status --signal=INT 4 " +
                          std::string(SAIL_BINARY_DIR) + "/bin/sail_run " + file.string() +
                          " --jobs 1 --out " + (out / "run").string() + " > " +
                          (out / "log.txt").string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  EXPECT_EQ(WEXITSTATUS(rc), 1);  // not completed
  const fs::path dir = out / "run" / "attitude";
  const auto j = readJson((dir / "summary.json").string());
  EXPECT_EQ(j["status"], "interrupted");
  EXPECT_TRUE(j.contains("reason"));
  const Csv csv = readCsv((dir / "timeseries.csv").string());
  EXPECT_GT(csv.rows.size(), 2u);
  EXPECT_FALSE(fs::exists(dir / "timeseries.csv.partial"));
  EXPECT_NEAR(j["sim_time_s"].get<double>(), csv.rows.back()[0], 1e-9);
  const sail::StateHistory h = sail::readStateHistory((dir / "states.h5").string());
  EXPECT_GT(h.numRows(), 0);
  EXPECT_FALSE(fs::exists(out / "run" / "av1"));  // the remaining run did not start
}

// One default for the av2 estimator's cut-off in both layers (the library's and the scenarios').
TEST(ScenarioRun, EstimatorCutoffDefaultsAgree) {
  EXPECT_EQ(sail::ScenarioConfig{}.estimatorCutoffHz, sail::EstimatorOptions{}.cutoffFrequency);
}

// summary.json's integrator statistics obey the integrator's and the schedule's invariants:
// one update per 1/rate (t_k = k/rate for k = 0..N-1: the run ends at t_N before the update
// due there), at least one step per hold interval, attempts = steps +
// rejections, a derivative evaluation per attempt at least, and the wall-time parts are
// non-negative and add up to no more than the run's wall time.
TEST(ScenarioRun, IntegratorStatisticsAreConsistent) {
  const fs::path out = scratch("statistics");
  const auto c = sail::parseScenario(
      scenarioText("controllers: [attitude, none]\nsimulation: {duration_s: 20}\n"
                   "control: {rate_hz: 10}\noutput: {interval_s: 1.0, plots: false}\n"),
      "statistics.yaml", ".");
  const auto results = sail::runScenario(c, out.string());
  ASSERT_EQ(results.size(), 2u);
  for (const auto& r : results) {
    SCOPED_TRACE(r.controller);
    ASSERT_EQ(r.status, sail::RunStatus::Completed) << r.reason;
    const auto j = readJson((out / r.controller / "summary.json").string());
    ASSERT_TRUE(j.contains("integrator_statistics"));
    const auto& s = j["integrator_statistics"];
    const long taken = s["steps_taken"], attempted = s["steps_attempted"];
    const long rejected = s["error_test_failures"], realizations = s["realizations"];
    const long events = s["events_handled"], updates = s["controller_updates"];
    EXPECT_GT(taken, 0);
    EXPECT_EQ(attempted, taken + rejected);
    EXPECT_GE(realizations, attempted);
    const bool controlled = r.controller != "none";
    // The default integrator of each run (docs/scenarios.md): rk3 controlled, rk_merson not.
    EXPECT_EQ(j["integrator"], controlled ? "rk3" : "rk_merson");
    EXPECT_EQ(updates, controlled ? 200 : 0);  // t = 0, 0.1, ..., 19.9
    if (controlled) {
      EXPECT_GE(taken, 200);  // the integrator stops at every update (200 intervals)
      EXPECT_GE(events, updates);
    }
    double parts = 0;
    for (const char* k : {"integration", "control", "output", "rendering"}) {
      const double w = s["wall_time_s"][k];
      EXPECT_GE(w, 0.0) << k;
      parts += w;
    }
    EXPECT_GT(s["wall_time_s"]["integration"].get<double>(), 0.0);
    EXPECT_EQ(s["wall_time_s"]["control"].get<double>() > 0.0, controlled);
    EXPECT_LE(parts, j["wall_time_s"].get<double>() + 1e-6);
  }
}

// --jobs 2 runs the controllers as parallel processes: the same files as one after another
// (time series identical byte for byte, the same summaries but for the wall times), a combined
// progress line, a log per run, and the comparison figure's inputs in place.
TEST(ScenarioRun, ParallelProcessesGiveTheSameResults) {
  const fs::path out = scratch("parallel");
  const fs::path file = out / "s.yaml";
  std::ofstream(file) << scenarioText(
      "controllers: [attitude, av1]\nsimulation: {duration_s: 10}\noutput: {plots: false}\n");
  auto run = [&](int jobs) {
    const fs::path dir = out / ("jobs" + std::to_string(jobs));
    const std::string cmd = std::string(SAIL_BINARY_DIR) + "/bin/sail_run " + file.string() +
                            " --jobs " + std::to_string(jobs) + " --out " + dir.string() + " > " +
                            (out / ("log" + std::to_string(jobs) + ".txt")).string() + " 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return dir;
  };
  const fs::path seq = run(1), par = run(2);
  auto text = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    EXPECT_TRUE(in) << p;
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  for (const char* c : {"attitude", "av1"}) {
    SCOPED_TRACE(c);
    EXPECT_EQ(text(seq / c / "timeseries.csv"), text(par / c / "timeseries.csv"));
    auto a = readJson((seq / c / "summary.json").string());
    auto b = readJson((par / c / "summary.json").string());
    EXPECT_EQ(b["status"], "completed");
    for (auto* j : {&a, &b}) {  // wall-clock quantities differ by nature
      j->erase("wall_time_s");
      j->erase("sim_seconds_per_wall_second");
      (*j)["integrator_statistics"].erase("wall_time_s");
    }
    EXPECT_EQ(a, b);
    EXPECT_TRUE(fs::exists(par / c / "run.log"));
  }
  EXPECT_NE(text(out / "log2.txt").find("runs:"), std::string::npos);  // combined progress
}

// --frames-of NAME renders that run's frames with sail_render. With --jobs 2 and three
// controllers it happens in the free slot as soon as that run completes (beside the third run):
// the frames are the same bytes as sail_render makes of the finished run by hand, the
// renderer's log ends in the run folder, nothing is left beside it. With --jobs 1 the frames
// are made after the runs, the same bytes again. A name that is not one of the scenario's
// controllers is refused before anything runs.
TEST(ScenarioRun, FramesOfOneRunDuringTheRemainingRuns) {
  const fs::path out = scratch("frames_of");
  const fs::path file = out / "s.yaml";
  std::ofstream(file) << scenarioText(
      "controllers: [attitude, av1, av2]\nsimulation: {duration_s: 10}\n"
      "output: {interval_s: 0.1, plots: false}\n");
  const std::string bin = std::string(SAIL_BINARY_DIR) + "/bin/";
  auto run = [&](const std::string& options, const std::string& name) {
    const std::string cmd = bin + "sail_run " + file.string() + " " + options + " --out " +
                            (out / name).string() + " > " + (out / (name + ".txt")).string() +
                            " 2>&1";
    return WEXITSTATUS(std::system(cmd.c_str()));
  };
  auto bytes = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  auto frames = [](const fs::path& dir) {
    std::vector<fs::path> v;
    if (fs::is_directory(dir))
      for (const auto& e : fs::directory_iterator(dir))
        if (e.path().extension() == ".png") v.push_back(e.path());
    std::sort(v.begin(), v.end());
    return v;
  };
  ASSERT_EQ(run("--jobs 2 --frames-of av1", "par"), 0);
  const fs::path runDir = out / "par" / "av1";
  const std::vector<fs::path> made = frames(runDir / "frames");
  // 101 saved states (0.1 s over 10 s), every 60th: rows 0 and 60.
  ASSERT_EQ(made.size(), 2u);
  EXPECT_TRUE(fs::exists(runDir / "render.log"));
  EXPECT_FALSE(fs::exists(out / "par" / ".av1.render.log"));
  EXPECT_TRUE(frames(out / "par" / "attitude" / "frames").empty());  // only the run asked for
  const std::string cmd = bin + "sail_render --run " + runDir.string() + " --frames " +
                          (out / "by_hand").string() + " --every 60 > " +
                          (out / "by_hand.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::vector<fs::path> byHand = frames(out / "by_hand");
  ASSERT_EQ(byHand.size(), made.size());
  for (std::size_t i = 0; i < made.size(); ++i)
    EXPECT_EQ(bytes(made[i]), bytes(byHand[i])) << made[i];
  ASSERT_EQ(run("--jobs 1 --frames-of av1", "seq"), 0);
  const std::vector<fs::path> seq = frames(out / "seq" / "av1" / "frames");
  ASSERT_EQ(seq.size(), made.size());
  for (std::size_t i = 0; i < made.size(); ++i) EXPECT_EQ(bytes(made[i]), bytes(seq[i])) << seq[i];
  // Refused before any run: not a controller, or not one of this scenario's.
  EXPECT_EQ(run("--frames-of pid", "bad1"), 2);
  EXPECT_NE(bytes(out / "bad1.txt").find("attitude, av1, av2, none"), std::string::npos);
  EXPECT_EQ(run("--frames-of none", "bad2"), 2);
  EXPECT_NE(
      bytes(out / "bad2.txt").find("not one of the scenario's controllers (attitude, av1, av2)"),
      std::string::npos);
  EXPECT_FALSE(fs::exists(out / "bad1"));
  EXPECT_FALSE(fs::exists(out / "bad2"));
}

// paper_maneuver with parallel runs: the comparison video is made once, by the parent, after
// all runs; no run process makes it (each used to render the whole video into the shared
// comparison/ folder as it finished). The frames of av1 are there too.
TEST(ScenarioRun, MainJobMakesTheComparisonVideoOnce) {
  const fs::path out = scratch("main_job_video");
  const std::string cmd = std::string(SAIL_BINARY_DIR) +
                          "/bin/paper_maneuver --set \"model={file: " + kModel +
                          ", modes: 10}\" --duration 20 --jobs 2 --out " + (out / "run").string() +
                          " > " + (out / "log.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  auto text = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  const std::string log = text(out / "log.txt");
  std::size_t videos = 0;
  for (std::size_t at = log.find("comparison video:"); at != std::string::npos;
       at = log.find("comparison video:", at + 1))
    ++videos;
  EXPECT_EQ(videos, 1u) << log;
  for (const char* c : {"attitude", "av1", "av2"}) {
    SCOPED_TRACE(c);
    const std::string runLog = text(out / "run" / c / "run.log");
    EXPECT_FALSE(runLog.empty());
    EXPECT_EQ(runLog.find("comparison"), std::string::npos) << runLog;
  }
  EXPECT_TRUE(fs::exists(out / "run" / "comparison" / "frame_000000.png"));
  EXPECT_TRUE(fs::exists(out / "run" / "av1" / "frames"));
  EXPECT_TRUE(fs::exists(out / "run" / "av1" / "render.log"));
}

// SIGINT to the parallel parent reaches every run: each publishes an interrupted summary and a
// valid time series.
TEST(ScenarioRun, ParallelInterruptReachesEveryRun) {
  const fs::path out = scratch("parallel_interrupt");
  const fs::path file = out / "s.yaml";
  std::ofstream(file) << scenarioText(
      "controllers: [attitude, av1]\nsimulation: {duration_s: 1.0e6}\noutput: {plots: false}\n");
  const std::string cmd = "timeout --preserve-status --signal=INT 6 " +
                          std::string(SAIL_BINARY_DIR) + "/bin/sail_run " + file.string() +
                          " --jobs 2 --out " + (out / "run").string() + " > " +
                          (out / "log.txt").string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  EXPECT_EQ(WEXITSTATUS(rc), 1);
  for (const char* c : {"attitude", "av1"}) {
    SCOPED_TRACE(c);
    const fs::path dir = out / "run" / c;
    const auto j = readJson((dir / "summary.json").string());
    EXPECT_EQ(j["status"], "interrupted");
    const Csv csv = readCsv((dir / "timeseries.csv").string());
    EXPECT_GT(csv.rows.size(), 1u);
    EXPECT_FALSE(fs::exists(dir / "timeseries.csv.partial"));
  }
}
