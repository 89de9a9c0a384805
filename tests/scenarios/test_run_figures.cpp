// The per-run and comparison figures: the series they are drawn from (vane seam, vane-plane
// rate, moving RMS, CSV by header name) against closed forms, and the figures themselves drawn
// by gnuplot from a small time series with every column a run writes.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "sail/common/child_process.h"
#include "sail/common/errors.h"
#include "sail/scenarios/run_output.h"
#include "sail_test_scratch.h"

namespace fs = std::filesystem;

namespace {
constexpr double kPi = 3.14159265358979323846;

// Width and height from a PNG's IHDR (bytes 16-23, big-endian).
std::pair<int, int> pngSize(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char b[24] = {};
  in.read(reinterpret_cast<char*>(b), 24);
  auto be = [&](int o) { return (b[o] << 24) | (b[o + 1] << 16) | (b[o + 2] << 8) | b[o + 3]; };
  return {be(16), be(20)};
}

// A timeseries.csv with the columns of a run (scenario_runner.cpp), in a shuffled order (the
// figures read them by name), a '#' line first; out-of-plane motion only (x1, x2 round-off).
void writeSeries(const std::string& path, double damping) {
  std::vector<std::string> h{"att_error_deg", "time_s"};
  for (int a = 1; a <= 2; ++a)
    for (int v = 1; v <= 4; ++v)
      h.push_back("alpha" + std::to_string(a) + "_v" + std::to_string(v) + "_deg");
  for (const char* b : {"hub_vel_e", "hub_disp_e", "b1_vel_e", "b1_disp_e", "s1_vel_e", "s1_disp_e",
                        "omega", "euler"})
    for (int i = 1; i <= 3; ++i)
      h.push_back(std::string(b) + std::to_string(i) + "_" +
                  (std::string(b).find("vel") != std::string::npos ? "m_s"
                   : std::string(b) == "omega"                     ? "deg_s"
                   : std::string(b) == "euler"                     ? "deg"
                                                                   : "m"));
  std::ofstream out(path);
  out << "# metadata line\n";
  for (size_t i = 0; i < h.size(); ++i) out << (i ? "," : "") << h[i];
  out << '\n';
  for (int k = 0; k <= 200; ++k) {
    const double t = 2.0 * k;
    for (size_t i = 0; i < h.size(); ++i) {
      double v = 1e-20 * std::sin(t);  // round-off
      if (h[i] == "time_s") v = t;
      if (h[i] == "att_error_deg") v = 100 * std::exp(-t / 80);
      if (h[i].rfind("alpha1", 0) == 0)
        v = std::fmod(t, 180.0) - 90;  // crosses the seam
      else if (h[i].rfind("alpha2", 0) == 0)
        v = 20 * std::sin(t / 50);
      else if (h[i].rfind("omega", 0) == 0 || h[i].rfind("euler", 0) == 0)
        v = std::cos(t / 100);
      else if (h[i].find("3_") != std::string::npos)
        v = 0.01 * std::exp(-damping * t) * std::sin(2 * kPi * t / 60);
      out << (i ? "," : "") << v;
    }
    out << '\n';
  }
}
}  // namespace

TEST(RunFigures, MovingRmsOfASineIsItsAmplitudeOverRootTwo) {
  std::vector<double> t, v, c;
  const double P = 60, A = 3;
  for (int k = 0; k <= 10000; ++k) {
    t.push_back(k * P / 100);
    v.push_back(A * std::sin(2 * kPi * t.back() / P));
    c.push_back(-2.5);
  }
  const std::vector<double> r = sail::calcMovingRms(t, v, 10 * P);
  for (size_t k = 600; k + 600 < t.size(); k += 97)
    EXPECT_NEAR(r[k], A / std::sqrt(2.0), 1e-3 * A) << "at t = " << t[k];
  for (double x : sail::calcMovingRms(t, c, 10 * P)) EXPECT_NEAR(x, 2.5, 1e-12);
}

TEST(RunFigures, VanePlaneRateIsTheRotationOfThePlaneAlsoAcrossTheSeam) {
  // A steady turn of alpha1 at 0.5 deg/s: the plane turns at 0.5 deg/s.
  const std::vector<double> t{0, 2, 4}, a1{10, 11, 12}, a2{0, 0, 0};
  const std::vector<double> r = sail::calcVanePlaneRateDegS(t, a1, a2);
  EXPECT_TRUE(std::isnan(r[0]));
  EXPECT_NEAR(r[1], 0.5, 1e-9);
  EXPECT_NEAR(r[2], 0.5, 1e-9);
  // (89, 0) to (-89, 0) is the plane of (91, 0): 2 degrees in 2 s, not 178.
  const std::vector<double> s = sail::calcVanePlaneRateDegS({0, 2}, {89, -89}, {0, 0});
  EXPECT_NEAR(s[1], 1.0, 1e-9);
}

TEST(RunFigures, SeamCrossingsAreFoundAndOrdinaryStepsAreNot) {
  const std::vector<bool> seam =
      sail::findVaneSeamCrossings({10, 20, 89, -89, -60, 80, -60}, {0, 0, 10, -10, -10, 10, 10});
  // -60 -> 80 (a2 -10 -> 10) is the plane of -100: across the seam; so is 80 -> -60 with the
  // same a2 (the plane of 120).
  const std::vector<bool> expected{false, false, false, true, false, true, true};
  EXPECT_EQ(seam, expected);
}

TEST(RunFigures, CsvIsReadByHeaderNameAndAMissingColumnIsNamed) {
  sail::test::ScratchDir dir;
  const std::string p = (dir.path() / "t.csv").string();
  std::ofstream(p) << "# a comment\nb,a\n1,2\n3,4.5\n";
  const sail::CsvTable t = sail::readCsvTable(p);
  EXPECT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.column("a"), (std::vector<double>{2, 4.5}));
  try {
    t.column("c");
    FAIL() << "no error for a missing column";
  } catch (const sail::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("t.csv: column 'c' missing"), std::string::npos)
        << e.what();
  }
  std::ofstream(p) << "a,b\n1\n";
  EXPECT_THROW(sail::readCsvTable(p), sail::IoError);
}

TEST(RunFigures, RunAndComparisonFiguresAreDrawn) {
  if (sail::findProgram("gnuplot").empty()) GTEST_SKIP() << "gnuplot is not installed";
  sail::test::ScratchDir dir;
  const std::string a = (dir.path() / "a.csv").string(), b = (dir.path() / "b.csv").string();
  writeSeries(a, 0.0);
  writeSeries(b, 0.01);
  const std::string run = (dir.path() / "run.png").string();
  const sail::FigureOutcome f = sail::plotRunFigure(a, run, "test run", {5.0, 12.0});
  ASSERT_EQ(f.status, sail::FigureStatus::Drawn) << f.message;
  EXPECT_EQ(pngSize(run), std::make_pair(1400, 2400));
  const std::string cmp = (dir.path() / "cmp.png").string();
  const sail::FigureOutcome g = sail::plotComparisonFigure({a, b}, {"x", "y"}, cmp, "compared");
  ASSERT_EQ(g.status, sail::FigureStatus::Drawn) << g.message;
  EXPECT_EQ(pngSize(cmp), std::make_pair(1400, 950));
  // A file without a needed column: the figure fails naming it, nothing is published.
  std::ofstream(b) << "time_s,att_error_deg\n0,1\n";
  const sail::FigureOutcome h = sail::plotComparisonFigure({a, b}, {"x", "y"}, cmp, "compared");
  EXPECT_TRUE(h.failed());
  EXPECT_NE(h.message.find("omega1_deg_s"), std::string::npos) << h.message;
  EXPECT_FALSE(fs::exists(cmp));
}
