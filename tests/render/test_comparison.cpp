// Tests of sail/render/comparison.h on the real 150 m paper sail (the simbody_sail fixture's
// model): three synthetic runs (states.h5 written by StateHistoryWriter, timeseries.csv with known
// series) rendered side by side. Checks: frame count and size, stale frames removed, parallel
// processes give byte-identical frames to one process, the time cursor moves across the charts
// at t / T, every sail panel shows its sail (coverage) and the run's own attitude (panels
// differ where the runs differ), the CSV reader and the errors.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "sail/geometry/constants.h"
#include "sail/render/comparison.h"
#include "sail/render/frame_reporter.h"
#include "sail/render/state_history.h"

namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path dir =
      fs::path(SAIL_BINARY_DIR) / "tests" / "scratch" / ("render_comparison_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

constexpr int kModes = 6;
constexpr double kT = 100.0;  // [s] run length

/// A run: rotation about x growing to \p finalDeg over kT, one mode ringing, and a CSV whose
/// attitude error falls linearly from 90 deg to 0 and whose b1 velocity is a constant c.
void writeRun(const fs::path& dir, double finalDeg, double b1, double tEnd = kT) {
  fs::create_directories(dir);
  sail::StateHistoryInfo info;
  info.modelFile = SAIL_PAPER_MODEL_FILE;
  info.modes = kModes;
  info.controller = dir.filename().string();
  info.scenario = "comparison_test";
  {
    sail::StateHistoryWriter w((dir / "states.h5").string(), info);
    for (double t = 0; t <= tEnd + 1e-9; t += 2.0) {
      sail::StateRecord r;
      r.time = t;
      const SimTK::Quaternion q(
          SimTK::Rotation(finalDeg * sail::kPi / 180 * t / kT, SimTK::UnitVec3(1, 0, 0)));
      r.q << q[0], q[1], q[2], q[3], 0, 0, 0;
      r.eta = Eigen::VectorXd::Zero(kModes);
      r.eta[0] = 0.5 * std::sin(0.3 * t);
      r.etaDot = Eigen::VectorXd::Zero(kModes);
      w.append(r);
    }
    w.close();
  }
  std::ofstream csv(dir / "timeseries.csv");
  csv << "# a synthetic run\ntime_s,att_error_deg,b1_vel_e1_m_s,b1_vel_e2_m_s,b1_vel_e3_m_s\n";
  for (double t = 0; t <= tEnd + 1e-9; t += 1.0)
    csv << t << "," << 90 * (1 - t / kT) << "," << 0.6 * b1 << "," << 0.0 << "," << 0.8 * b1
        << "\n";
}

std::vector<sail::ComparisonRun> threeRuns(const fs::path& root) {
  writeRun(root / "attitude", 60, 2e-3);
  writeRun(root / "av1", -40, 1e-3);
  writeRun(root / "av2", 20, 0.5e-3);
  return {{(root / "attitude").string(), ""},
          {(root / "av1").string(), ""},
          {(root / "av2").string(), "AV2"}};
}

/// Column of the brightest near-white vertical run in the chart area (the cursor).
int cursorColumn(const sail::Image& im, int y0, int y1) {
  int best = -1, bestCount = 0;
  for (int x = 0; x < im.width; ++x) {
    int n = 0;
    for (int y = y0; y < y1; ++y) {
      const auto* p = im.pixel(x, y);
      n += p[0] > 225 && p[1] > 225 && p[2] > 225;
    }
    if (n > bestCount) {
      bestCount = n;
      best = x;
    }
  }
  return best;
}

TEST(Comparison, FramesParallelEqualSerialAndCursorMoves) {
  const fs::path root = scratch("frames");
  const auto runs = threeRuns(root);
  sail::ComparisonOptions opt;
  opt.width = 960;
  opt.height = 540;
  opt.frames = 5;
  opt.mp4 = false;
  opt.jobs = 1;
  // A stale frame beyond the new count must not survive (ffmpeg would show it).
  fs::create_directories(root / "serial");
  sail::writePng(sail::Image(4, 4), (root / "serial" / sail::makeFrameName(7)).string());
  const sail::ComparisonResult serial =
      sail::renderComparison(runs, (root / "serial").string(), opt);
  EXPECT_EQ(serial.frames, 5);
  EXPECT_FALSE(fs::exists(root / "serial" / sail::makeFrameName(7)));
  opt.jobs = 3;
  sail::renderComparison(runs, (root / "parallel").string(), opt);
  const int chartTop = static_cast<int>(std::lround(540 - 0.34 * 540));
  int lastCursor = -1;
  for (int i = 0; i < 5; ++i) {
    const sail::Image a = sail::readPng((root / "serial" / sail::makeFrameName(i)).string());
    const sail::Image b = sail::readPng((root / "parallel" / sail::makeFrameName(i)).string());
    ASSERT_EQ(a.width, 960);
    ASSERT_EQ(a.height, 540);
    EXPECT_EQ(a.rgba, b.rgba) << "frame " << i << ": parallel processes differ from one process";
    // The cursor sits at t_i / T of the chart width (plot area between its margins).
    const int x = cursorColumn(a, chartTop + 10, 540 - 20);
    EXPECT_GT(x, lastCursor);
    lastCursor = x;
    // Each of the three panels shows a sail: many non-background pixels in its middle.
    for (int k = 0; k < 3; ++k) {
      int lit = 0, total = 0;
      for (int y = chartTop / 4; y < chartTop * 3 / 4; ++y)
        for (int xx = k * 320 + 40; xx < (k + 1) * 320 - 40; ++xx) {
          const auto* p = a.pixel(xx, y);
          lit += (p[0] + p[1] + p[2]) > 150;
          ++total;
        }
      EXPECT_GT(double(lit) / total, 0.10) << "frame " << i << " panel " << k;
    }
  }
  EXPECT_FALSE(fs::exists(root / "parallel" / sail::makeFrameName(5)));
  // Cursor spacing: from t = 0 to t = T it spans the plot area; the quarter steps are even.
  const sail::Image f0 = sail::readPng((root / "serial" / sail::makeFrameName(0)).string());
  const sail::Image f2 = sail::readPng((root / "serial" / sail::makeFrameName(2)).string());
  const sail::Image f4 = sail::readPng((root / "serial" / sail::makeFrameName(4)).string());
  const int x0 = cursorColumn(f0, chartTop + 10, 520), x2 = cursorColumn(f2, chartTop + 10, 520),
            x4 = cursorColumn(f4, chartTop + 10, 520);
  EXPECT_NEAR(x2 - x0, x4 - x2, 2);
  EXPECT_GT(x4 - x0, 960 / 2);
  // The runs differ in attitude at the end: the panels of frame 4 differ from each other,
  // at frame 0 (same attitude, same eta) panel 1 and 2 are alike apart from the captions.
  auto panelDiff = [](const sail::Image& im, int k1, int k2, int y0, int y1) {
    long d = 0;
    for (int y = y0; y < y1; ++y)
      for (int x = 8; x < 312; ++x)
        for (int c = 0; c < 3; ++c)
          d += std::abs(int(im.pixel(k1 * 320 + x, y)[c]) - int(im.pixel(k2 * 320 + x, y)[c]));
    return double(d) / ((y1 - y0) * 304 * 3);
  };
  EXPECT_LT(panelDiff(f0, 1, 2, 60, chartTop - 80), 1.0);
  EXPECT_GT(panelDiff(f4, 1, 2, 60, chartTop - 80), 5.0);
}

TEST(Comparison, ShortestRunSetsTheSpanAndCsvIsChecked) {
  const fs::path root = scratch("inputs");
  writeRun(root / "a", 30, 1e-3);
  writeRun(root / "b", 30, 1e-3, 50.0);  // ends at 50 s
  const sail::ComparisonSeries s =
      sail::readComparisonSeries((root / "a" / "timeseries.csv").string());
  ASSERT_EQ(s.time.size(), 101u);
  EXPECT_DOUBLE_EQ(s.attErrorDeg[50], 45.0);
  EXPECT_NEAR(s.b1VelMmS[3], 1.0, 1e-12);  // |(0.6, 0, 0.8)| mm/s
  sail::ComparisonOptions opt;
  opt.width = 640;
  opt.height = 360;
  opt.frames = 3;
  opt.mp4 = false;
  opt.jobs = 2;
  const auto r = sail::renderComparison({{(root / "a").string(), ""}, {(root / "b").string(), ""}},
                                        (root / "out").string(), opt);
  EXPECT_EQ(r.frames, 3);
  EXPECT_TRUE(fs::exists(root / "out" / sail::makeFrameName(2)));

  // Errors name the file and the problem; nothing is written before the inputs are checked.
  {
    std::ofstream bad(root / "a" / "timeseries.csv");
    bad << "time_s,att_error_deg,b1_vel_e1_m_s,b1_vel_e2_m_s\n0,1,2,3\n";
  }
  try {
    sail::renderComparison({{(root / "a").string(), ""}}, (root / "never").string(), opt);
    FAIL() << "missing column accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("b1_vel_e3_m_s"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("timeseries.csv"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(root / "never"));
  {
    std::ofstream bad(root / "a" / "timeseries.csv");
    bad << "time_s,att_error_deg,b1_vel_e1_m_s,b1_vel_e2_m_s,b1_vel_e3_m_s\n0,1,2,3,x\n";
  }
  EXPECT_THROW(sail::readComparisonSeries((root / "a" / "timeseries.csv").string()),
               std::runtime_error);
  sail::ComparisonOptions badOpt = opt;
  badOpt.frames = 1;
  try {
    sail::renderComparison({{(root / "b").string(), ""}}, (root / "never").string(), badOpt);
    FAIL() << "frames = 1 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("frames = 1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(sail::renderComparison({}, (root / "never").string(), opt), std::invalid_argument);
  EXPECT_THROW(
      sail::renderComparison({{(root / "missing").string(), ""}}, (root / "never").string(), opt),
      std::runtime_error);
  EXPECT_FALSE(fs::exists(root / "never"));
}

}  // namespace
