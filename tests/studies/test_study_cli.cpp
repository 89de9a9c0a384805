// End-to-end tests of sail_sweep on the real 150 m sail (coarse mesh, 6 modes, 100 s, 1 Hz
// control to keep them fast): outputs, rerun of one run with sail_run, resume, refusal of a
// changed study, failures recorded, sail dispersions through the model cache, and (in
// test_study_slurm) the Slurm executor against the local one.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <set>
#include <sstream>

#include "study_test_util.h"

using namespace studytest;

TEST(StudyCli, RunsCollectsAndRerunReproduces) {
  const fs::path d = scratch("cli_basic");
  writeStudy(d, "study.yaml", 2, "");
  const Cmd r = sh(sweep() + " " + q(d / "study.yaml") + " --jobs 2 --out " + q(d / "out"));
  ASSERT_EQ(r.rc, 0) << r.out;
  const CsvTable t = readCsvTable(d / "out" / "study.csv");
  ASSERT_EQ(t.rows.size(), 4u);  // 2 controllers x 2 samples
  for (const auto& row : t.rows) EXPECT_EQ(row[t.col("status")], "completed") << t.text;
  // study.json statistics agree with the CSV.
  const nlohmann::json j = nlohmann::json::parse(readText(d / "out" / "study.json"));
  EXPECT_EQ(j["completed"], 4);
  // A metric that some runs lack (settling_time_s: empty for a run that never settled, null
  // in its summary) is counted over the runs that have it; the others agree run for run.
  double mx = -1, errMax = -1;
  int settled = 0;
  for (const auto& row : t.rows) {
    errMax = std::max(errMax, std::stod(row[t.col("final_attitude_error_deg")]));
    if (row[t.col("settling_time_s")].empty()) continue;
    ++settled;
    mx = std::max(mx, std::stod(row[t.col("settling_time_s")]));
  }
  EXPECT_DOUBLE_EQ(j["metrics"]["final_attitude_error_deg"]["max"].get<double>(), errMax);
  EXPECT_EQ(j["metrics"]["settling_time_s"]["n"].get<int>(), settled);
  if (settled > 0)
    EXPECT_DOUBLE_EQ(j["metrics"]["settling_time_s"]["max"].get<double>(), mx);
  else  // 100 s into the 105 deg maneuver: none settled
    EXPECT_TRUE(j["metrics"]["settling_time_s"]["max"].is_null());
  EXPECT_EQ(j["grid"].size(), 2u);
  EXPECT_EQ(j["paired"][0]["metrics"]["b1_tip_velocity_rms_m_s"]["pairs"], 2);
  EXPECT_TRUE(fs::exists(d / "out" / "plots" / "histograms.png"));
  EXPECT_TRUE(fs::exists(d / "out" / "plots" / "envelope.png"));
  // Default keep: the decimated series, no full time series or states.
  const fs::path run1 = d / "out" / "runs" / "00001";
  EXPECT_TRUE(fs::exists(run1 / "series.csv"));
  EXPECT_FALSE(fs::exists(run1 / "out" / "attitude" / "timeseries.csv"));
  EXPECT_FALSE(fs::exists(run1 / "out" / "attitude" / "states.h5"));
  // The disk estimate printed with the plan (the bound of docs/monte_carlo.md is stated in it)
  // is within 25 % of what the run folders take (allocated blocks).
  const auto at = r.out.find(" (about ");
  ASSERT_NE(at, std::string::npos) << r.out;
  std::istringstream est(r.out.substr(at + 8));
  double estimate = 0;
  std::string unit;
  est >> estimate >> unit;
  estimate *= unit == "kB" ? 1e3 : unit == "MB" ? 1e6 : 1.0;
  double used = 0;
  for (const auto& e : fs::recursive_directory_iterator(d / "out" / "runs")) {
    struct stat sb {};
    if (::lstat(e.path().c_str(), &sb) == 0) used += 512.0 * sb.st_blocks;
  }
  EXPECT_NEAR(estimate, used, 0.25 * used) << r.out;

  // Rerun run 1 alone with sail_run from another folder: the same numbers.
  const Cmd rr = sh("cd " + q(d) + " && " + q(bin("sail_run")) + " " + q(run1 / "scenario.yaml") +
                    " --out rerun");
  ASSERT_EQ(rr.rc, 0) << rr.out;
  const nlohmann::json again =
      nlohmann::json::parse(readText(d / "rerun" / "attitude" / "summary.json"));
  const nlohmann::json res = nlohmann::json::parse(readText(run1 / "result.json"));
  for (const char* m : {"final_attitude_error_deg", "settling_time_s", "mean_vane_rate_deg_s",
                        "peak_vane_rate_deg_s"})
    EXPECT_EQ(again[m], res["metrics"][m]) << m;  // numbers bit for bit; null (never settled)
  EXPECT_EQ(again["residual_vibration"]["b1_tip_velocity_rms_m_s"].get<double>(),
            res["metrics"]["b1_tip_velocity_rms_m_s"].get<double>());
  EXPECT_EQ(again["residual_vibration"]["s1_velocity_rms_m_s"].get<double>(),
            res["metrics"]["s1_velocity_rms_m_s"].get<double>());
}

TEST(StudyCli, ResumeRunsOnlyMissingRunsAndChangedStudyIsRefused) {
  const fs::path d = scratch("cli_resume");
  writeStudy(d, "study.yaml", 3, "");
  ASSERT_EQ(sh(sweep() + " " + q(d / "study.yaml") + " --jobs 2 --out " + q(d / "out")).rc, 0);
  // Simulate an interrupted study: two runs lost their results.
  const fs::path runs = d / "out" / "runs";
  fs::remove(runs / "00001" / "result.json");
  fs::remove(runs / "00004" / "result.json");
  const auto before = fs::last_write_time(runs / "00000" / "result.json");
  const std::string logBefore = readText(runs / "00000" / "run.log");
  const Cmd r = sh(sweep() + " " + q(d / "study.yaml") + " --jobs 2 --out " + q(d / "out"));
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("6 runs (2 grid points x 3 samples), 2 to run"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(runs / "00001" / "result.json"));
  EXPECT_TRUE(fs::exists(runs / "00004" / "result.json"));
  EXPECT_EQ(fs::last_write_time(runs / "00000" / "result.json"), before);
  EXPECT_EQ(readText(runs / "00000" / "run.log"), logBefore);
  const CsvTable t = readCsvTable(d / "out" / "study.csv");
  ASSERT_EQ(t.rows.size(), 6u);
  for (const auto& row : t.rows) EXPECT_EQ(row[t.col("status")], "completed");
  // A complete study runs nothing.
  const Cmd again = sh(sweep() + " " + q(d / "study.yaml") + " --out " + q(d / "out"));
  EXPECT_NE(again.out.find("0 to run"), std::string::npos) << again.out;

  // A changed study file is refused with a clear message, exit 2, nothing written.
  writeStudy(d, "study.yaml", 4, "");
  const auto csvTime = fs::last_write_time(d / "out" / "study.csv");
  const Cmd changed = sh(sweep() + " " + q(d / "study.yaml") + " --out " + q(d / "out"));
  EXPECT_EQ(changed.rc, 2) << changed.out;
  EXPECT_NE(changed.out.find("different study"), std::string::npos) << changed.out;
  EXPECT_FALSE(fs::exists(runs / "00006"));
  EXPECT_EQ(fs::last_write_time(d / "out" / "study.csv"), csvTime);
}

TEST(StudyCli, FailingRunsAreRecordedAndTheStudyContinues) {
  const fs::path d = scratch("cli_fail");
  // Grid over the model: one model file does not exist (fails inside sail_run, at run time);
  // a dispersed membrane thickness around 0 gives invalid sails (caught before running).
  writeText(d / "study.yaml",
            "name: failing\nscenario: " +
                (fs::path(SAIL_SOURCE_DIR) / "scenarios/configs/paper_maneuver.yaml").string() +
                "\nset: {" + std::string(kFastSet) +
                "}\n"
                "grid:\n  controllers: [av1]\n  gains.k: [5, -1]\n"
                "monte_carlo:\n  runs: 4\n  seed: 1\n  dispersions:\n"
                "    sail.membrane.thickness: {dist: normal, mean: 1.0e-6, std: 2.0e-6}\n");
  const Cmd r = sh(sweep() + " " + q(d / "study.yaml") + " --jobs 2 --out " + q(d / "out"));
  EXPECT_EQ(r.rc, 1) << r.out;  // some runs failed, the study completed
  const CsvTable t = readCsvTable(d / "out" / "study.csv");
  ASSERT_EQ(t.rows.size(), 8u);
  int completed = 0;
  for (const auto& row : t.rows) {
    const std::string st = row[t.col("status")], why = row[t.col("reason")];
    const double thick = std::stod(row[t.col("sail.membrane.thickness")]);
    const int idx = std::stoi(row[t.col("index")]);
    if (thick <= 0) {
      EXPECT_EQ(st, "failed");
      EXPECT_NE(why.find("run " + std::to_string(idx)), std::string::npos) << why;
      EXPECT_NE(why.find("sail.membrane.thickness = "), std::string::npos) << why;
      EXPECT_NE(why.find("thickness"), std::string::npos) << why;
    } else if (row[t.col("gains.k")] == "-1") {
      EXPECT_EQ(st, "failed");
      EXPECT_NE(why.find("gains.k"), std::string::npos) << why;
    } else {
      EXPECT_EQ(st, "completed") << why;
      ++completed;
    }
  }
  EXPECT_GT(completed, 0);
  const nlohmann::json j = nlohmann::json::parse(readText(d / "out" / "study.json"));
  EXPECT_EQ(j["failed"].get<int>() + j["completed"].get<int>(), 8);
  EXPECT_EQ(j["failures"].size(), j["failed"].get<size_t>());
}

TEST(StudyCli, RuntimeFailureIsRecordedWithReason) {
  const fs::path d = scratch("cli_runtime_fail");
  // A model file that is not HDF5: sail_run fails when it loads it.
  writeText(d / "missing.h5", "not an HDF5 file");
  writeText(d / "study.yaml", "name: rtfail\nscenario: " + (d / "base.yaml").string() +
                                  "\n"
                                  "grid:\n  controllers: [av1, av2]\n");
  writeText(d / "base.yaml", "name: b\nmodel: {file: " + (d / "missing.h5").string() +
                                 ", modes: 2}\nsimulation: {duration_s: 10}\n");
  const Cmd r = sh(sweep() + " " + q(d / "study.yaml") + " --jobs 2 --out " + q(d / "out"));
  EXPECT_EQ(r.rc, 1) << r.out;
  const CsvTable t = readCsvTable(d / "out" / "study.csv");
  ASSERT_EQ(t.rows.size(), 2u);
  for (const auto& row : t.rows) {
    EXPECT_EQ(row[t.col("status")], "failed");
    EXPECT_NE(row[t.col("reason")].find("missing.h5"), std::string::npos) << row[t.col("reason")];
  }
}

TEST(StudyCli, DispersedSailIsExportedOncePerDistinctSail) {
  const fs::path d = scratch("cli_sail_cache");
  // 3 controllers share each sample's sail (paired): 2 samples -> 2 distinct sails, 6 runs.
  writeText(d / "study.yaml",
            "name: sails\nscenario: " +
                (fs::path(SAIL_SOURCE_DIR) / "scenarios/configs/paper_maneuver.yaml").string() +
                "\nset: {" + std::string(kFastSet) +
                "}\n"
                "grid:\n  controllers: [attitude, av1, av2]\n"
                "monte_carlo:\n  runs: 2\n  seed: 4\n  dispersions:\n"
                "    sail.pretension.centroid_von_mises: {dist: uniform, low: 5000, high: 9000}\n"
                "    sail.vanes.leg: {dist: normal, std: 0.5}\n");
  const Cmd r = sh(sweep() + " " + q(d / "study.yaml") + " --jobs 2 --out " + q(d / "out"));
  ASSERT_EQ(r.rc, 0) << r.out;
  int exports = 0, cached = 0;
  for (int i = 0; i < 6; ++i) {
    const std::string log = readText(d / "out" / "runs" / ("0000" + std::to_string(i)) / "run.log");
    exports += log.find("model: exporting") != std::string::npos;
    cached += log.find("model: using cached") != std::string::npos;
  }
  EXPECT_EQ(exports, 2);
  EXPECT_EQ(cached, 4);
  std::set<std::string> models;
  for (const auto& e : fs::directory_iterator(d / "out" / "cache"))
    if (e.path().extension() == ".h5") models.insert(e.path().filename().string());
  EXPECT_EQ(models.size(), 2u);
  // The resolved sail holds the drawn values.
  const CsvTable t = readCsvTable(d / "out" / "study.csv");
  const std::string sail = readText(d / "out" / "runs" / "00004" / "sail.yaml");
  EXPECT_NE(
      sail.find("centroid_von_mises: " + t.rows[4][t.col("sail.pretension.centroid_von_mises")]),
      std::string::npos)
      << sail;
}

TEST(StudyCli, ConcurrentRunsOfOneSailExportItOnce) {
  const fs::path d = scratch("cli_sail_concurrent");
  // One sample, four controllers, four processes: all four runs share one dispersed sail.
  writeText(d / "study.yaml",
            "name: one_sail\nscenario: " +
                (fs::path(SAIL_SOURCE_DIR) / "scenarios/configs/paper_maneuver.yaml").string() +
                "\nset: {" + std::string(kFastSet) +
                "}\n"
                "grid:\n  controllers: [attitude, av1, av2, none]\n"
                "monte_carlo:\n  runs: 1\n  seed: 8\n  dispersions:\n"
                "    sail.vanes.leg: {dist: uniform, low: 14, high: 16}\n");
  const Cmd r = sh(sweep() + " " + q(d / "study.yaml") + " --jobs 4 --out " + q(d / "out"));
  ASSERT_EQ(r.rc, 0) << r.out;
  int exports = 0;
  for (int i = 0; i < 4; ++i)
    exports += readText(d / "out" / "runs" / ("0000" + std::to_string(i)) / "run.log")
                   .find("model: exporting") != std::string::npos;
  EXPECT_EQ(exports, 1);
  int models = 0;
  for (const auto& e : fs::directory_iterator(d / "out" / "cache"))
    models += e.path().extension() == ".h5";
  EXPECT_EQ(models, 1);
  const CsvTable t = readCsvTable(d / "out" / "study.csv");
  for (const auto& row : t.rows)
    EXPECT_EQ(row[t.col("status")], "completed") << row[t.col("reason")];
}
