// The sampled-loop analysis (spillover_analysis --discrete / --min-rate) against simulation on
// the 150 m paper sail (the fixture's 30-mode export, 20 modes kept): a control rate the
// analysis calls unstable makes the vibration energy (timeseries.csv elastic_energy_J) grow in
// sail_run, a rate it calls stable does not. The long version with its numbers:
// scripts/sampled_loop_validation.sh and docs/controllers.md ("The sampled loop").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "sail/common/child_process.h"
#include "support/scratch_dir.h"

namespace fs = std::filesystem;

namespace {

const std::string kBin = std::string(SAIL_BINARY_DIR) + "/bin/";
const std::string kPaper30 = std::string(SAIL_BINARY_DIR) + "/tests/scenario_paper_30.h5";
const std::string kModel = "model={file: " + kPaper30 + ", modes: 20}";
const std::string kController = "av1";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Runs bin/argv[0] with the other arguments, output into \p log; true when it exits 0.
::testing::AssertionResult run(std::vector<std::string> argv, const fs::path& log) {
  argv[0] = kBin + argv[0];
  sail::ProcessOptions o;
  o.outputFile = log.string();
  o.stdinFromNull = true;
  const sail::ProcessResult r = sail::runProcess(argv, o);
  if (r.succeeded()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << r.describe() << ":\n" << slurp(log);
}

nlohmann::json discrete(const fs::path& d, double rateHz) {
  const fs::path json = d / ("discrete_" + std::to_string(rateHz) + ".json");
  EXPECT_TRUE(run({"spillover_analysis", "--discrete", "--rate-hz", std::to_string(rateHz),
                   "--json", json.string(), "--set", kModel, "--set",
                   "controllers=[" + kController + "]", "--out", (d / "spill").string()},
                  d / "discrete.log"));
  const nlohmann::json j = nlohmann::json::parse(slurp(json));
  return j.at("results").at(0);
}

// elastic_energy_J [J] every 10 s of a hold of the target attitude, every mode started at
// eta' = 1e-3 kg^1/2 m/s (the Sun's pressure on the membranes adds the larger static part).
std::vector<double> elasticEnergy(const fs::path& d, double rateHz, double duration) {
  std::ostringstream name;
  name << "hold_" << rateHz;
  const fs::path yaml = d / (name.str() + ".yaml");
  std::ofstream(yaml) << "name: " << name.str() << "\nmodel: {file: " << kPaper30
                      << ", modes: 20}\ncontrollers: [" << kController
                      << "]\ncontrol: {rate_hz: " << rateHz
                      << "}\nattitude: {initial_euler_deg: [60, -60, -45], target_euler_deg: "
                         "[60, -60, -45]}\ndynamics: {initial_modal_rate: 1.0e-3}\n"
                         "simulation: {duration_s: "
                      << duration << "}\noutput: {interval_s: 10, states: false, plots: false}\n";
  EXPECT_TRUE(run({"sail_run", yaml.string(), "--no-render", "--out", (d / name.str()).string()},
                  d / (name.str() + ".log")));
  std::ifstream csv(d / name.str() / kController / "timeseries.csv");
  std::string line;
  int column = -1;
  std::vector<double> e;
  while (std::getline(csv, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (column < 0) {
      for (std::size_t i = 0; i < cells.size(); ++i)
        if (cells[i] == "elastic_energy_J") column = static_cast<int>(i);
      EXPECT_GE(column, 0) << "no elastic_energy_J column";
      if (column < 0) return e;
      continue;
    }
    e.push_back(std::stod(cells.at(static_cast<std::size_t>(column))));
  }
  return e;
}

TEST(SampledLoop, UnstableRateDivergesInSimulationAndStableRateDoesNot) {
  const fs::path d = sail::test::scratchDir();
  const fs::path json = d / "min_rate.json";
  ASSERT_TRUE(run({"spillover_analysis", "--min-rate", "--json", json.string(), "--set", kModel,
                   "--set", "controllers=[" + kController + "]", "--out", (d / "spill").string()},
                  d / "min_rate.log"));
  const nlohmann::json m = nlohmann::json::parse(slurp(json));
  const double minRate = m.at("controllers").at(kController).at("min_stable_rate_hz");
  ASSERT_GT(minRate, 0.0);
  ASSERT_LT(minRate, 1.0);  // the shipped Monte Carlo study runs at 1 Hz with 20 modes

  // 0.03 Hz: the pair of modes at 0.01475 Hz, strongly damped by the vanes at high rates, sits
  // just below the Nyquist frequency (0.015 Hz): the held forces pump it (docs/controllers.md).
  // Slower rates alias other, less excited modes, whose growth the total energy hides longer.
  const double unstableRate = 0.03, stableRate = 1.25 * minRate;
  ASSERT_LT(unstableRate, minRate);
  const nlohmann::json u = discrete(d, unstableRate), s = discrete(d, stableRate);
  ASSERT_FALSE(u.at("stable").get<bool>());
  ASSERT_TRUE(s.at("stable").get<bool>());
  const double growth = u.at("growth_rate_1_s");  // [1/s] of the amplitude
  ASSERT_GT(growth, 1e-3);
  // 4000 s: the linear growth e^(2 growth t) of the energy until the vanes saturate (about
  // 0.5 mN at this Sun angle, after some 2500 s), then a bounded oscillation.
  const double duration = 4000;

  const std::vector<double> eu = elasticEnergy(d, unstableRate, duration);
  const std::vector<double> es = elasticEnergy(d, stableRate, duration);
  ASSERT_GT(eu.size(), 10u);
  ASSERT_GT(es.size(), 10u);
  // Compare the last tenth with the first tenth of each run (oscillating energy: maxima).
  auto peak = [](const std::vector<double>& v, std::size_t from, std::size_t to) {
    double p = 0;
    for (std::size_t i = from; i < to; ++i) p = std::max(p, v[i]);
    return p;
  };
  const std::size_t nu = eu.size(), ns = es.size();
  EXPECT_GT(peak(eu, nu - nu / 10, nu), 3.0 * peak(eu, 0, nu / 10))
      << "unstable by the analysis at " << unstableRate << " Hz, growth " << growth << " 1/s";
  EXPECT_LT(peak(es, ns - ns / 10, ns), peak(es, 0, ns / 10))
      << "stable by the analysis at " << stableRate << " Hz";
}

TEST(SampledLoop, DiscreteReportHasMarginsAndFigures) {
  const fs::path d = sail::test::scratchDir();
  const nlohmann::json r = discrete(d, 1.0);
  EXPECT_TRUE(r.at("stable").get<bool>());
  // The undamped modes no vane drives stay on the unit circle; every other one inside it.
  EXPECT_LE(r.at("max_abs_z").get<double>(), 1.0 + 1e-9);
  EXPECT_GT(r.at("marginal_eigenvalues").get<int>(), 0);
  EXPECT_LT(r.at("max_abs_z_off_unit_circle").get<double>(), 1.0);
  EXPECT_EQ(r.at("modes").get<int>(), 20);
  EXPECT_EQ(r.at("eigenvalues_z").size(), 2u * (3u + 20u));
  EXPECT_EQ(r.at("margins").at("loops").size(), 8u);
  EXPECT_TRUE(fs::exists(d / "spill" / ("loops_" + kController + ".csv")));
  if (!sail::findProgram("gnuplot").empty()) {
    EXPECT_TRUE(fs::exists(d / "spill" / "plots" / ("bode_" + kController + ".png")));
    EXPECT_TRUE(fs::exists(d / "spill" / "plots" / ("nyquist_" + kController + ".png")));
  }
}

// At 100 Hz the sampled loop's eigenvalues s = R log z are the continuous analysis's (the
// exact allocation, as there), within 1e-3 relative, on the real sail.
TEST(SampledLoop, TendsToTheContinuousAnalysisAt100Hz) {
  const fs::path d = sail::test::scratchDir();
  const std::string out = (d / "spill").string();
  ASSERT_TRUE(run({"spillover_analysis", "--set", kModel, "--out", out}, d / "continuous.log"));
  const fs::path json = d / "discrete_100.json";
  ASSERT_TRUE(run({"spillover_analysis", "--discrete", "--rate-hz", "100", "--allocation", "exact",
                   "--json", json.string(), "--set", kModel, "--out", out},
                  d / "discrete.log"));
  const nlohmann::json j = nlohmann::json::parse(slurp(json));
  for (const nlohmann::json& r : j.at("results")) {
    const std::string c = r.at("controller");
    std::ifstream csv(d / "spill" / ("eigenvalues_" + c + ".csv"));
    std::string line;
    std::getline(csv, line);  // header
    std::vector<std::complex<double>> cont;
    for (double re, im; std::getline(csv, line);) {
      std::sscanf(line.c_str(), "%lf,%lf", &re, &im);
      cont.emplace_back(re, im);
    }
    ASSERT_EQ(cont.size(), 2u * (6u + 20u)) << c;
    double worst = 0;
    for (const nlohmann::json& e : r.at("eigenvalues_z")) {
      const std::complex<double> s = 100.0 * std::log(std::complex<double>(e[0], e[1]));
      double best = HUGE_VAL;
      for (const auto& x : cont) best = std::min(best, std::abs(s - x));
      worst = std::max(worst, best / std::abs(s));
    }
    EXPECT_LT(worst, 1e-3) << c;
    EXPECT_EQ(r.at("eigenvalues_z").size(), 2u * (3u + 20u)) << c;
  }
}

}  // namespace
