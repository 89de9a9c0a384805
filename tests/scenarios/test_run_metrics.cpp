// The run metrics of summary.json (sail::fillRunMetrics) on synthetic samples whose settling
// time, RMS and energy drift are known by construction.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sail/scenarios/run_metrics.h"

namespace {

// Samples at t = 0, 1, ..., 1000 s.
std::vector<sail::RunSample> makeSamples() {
  std::vector<sail::RunSample> v;
  for (int i = 0; i <= 1000; ++i) {
    sail::RunSample s;
    s.t = i;
    s.errDeg = 30.0 * std::exp(-s.t / 100.0);  // crosses 1 deg at 100 ln 30 = 340.12 s
    // Elastic speeds: large before the last 20 % of the run, known values inside it.
    s.b1Speed = s.t < 800 ? 50.0 : 2.0;
    s.s1Speed = s.t < 800 ? 70.0 : (i % 2 == 0 ? 3.0 : 4.0);
    s.energy = 10.0 * (1 + 1e-6 * s.t);  // drifts by 1e-3 over 1000 s
    v.push_back(s);
  }
  return v;
}

TEST(RunMetrics, SyntheticSamplesGiveTheKnownValues) {
  const auto samples = makeSamples();
  sail::RunSummary r;
  r.energyDriftMeaningful = true;
  sail::fillRunMetrics(r, samples);
  EXPECT_DOUBLE_EQ(r.finalAttitudeErrorDeg, 30.0 * std::exp(-10.0));
  // Last sample above 1 deg: floor(100 ln 30) = 340 s.
  EXPECT_DOUBLE_EQ(r.settlingTime, std::floor(100 * std::log(30.0)));
  // Window t >= 800 s: 201 samples, b1 constant 2; s1 3 on the 101 even, 4 on the 100 odd ones.
  EXPECT_NEAR(r.b1TipVelocityRms, 2.0, 1e-14);
  EXPECT_NEAR(r.s1VelocityRms, std::sqrt((101 * 9.0 + 100 * 16.0) / 201), 1e-14);
  EXPECT_NEAR(r.energyDriftRel, 1e-3, 1e-14);
}

TEST(RunMetrics, SettlingIsTheLastExcursionAboveOneDegree) {
  auto samples = makeSamples();
  samples[600].errDeg = 1.5;  // a late excursion re-opens the settling time
  samples[601].errDeg = 1.0;  // exactly 1 deg is settled
  sail::RunSummary r;
  sail::fillRunMetrics(r, samples);
  EXPECT_DOUBLE_EQ(r.settlingTime, 600.0);
  for (auto& s : samples) s.errDeg = 0.5;  // never above 1 deg
  sail::fillRunMetrics(r, samples);
  EXPECT_DOUBLE_EQ(r.settlingTime, 0.0);
}

// Issue 24: a run still more than 1 deg off at its end never settled: no settling time
// (NaN here, null in summary.json), not the run's length.
TEST(RunMetrics, ARunThatNeverSettledHasNoSettlingTime) {
  auto samples = makeSamples();
  sail::RunSummary r;
  sail::fillRunMetrics(r, samples);
  EXPECT_TRUE(r.settled);
  samples.back().errDeg = 102.0;  // off at the end, within 1 deg before
  sail::fillRunMetrics(r, samples);
  EXPECT_FALSE(r.settled);
  EXPECT_TRUE(std::isnan(r.settlingTime));
  EXPECT_DOUBLE_EQ(r.finalAttitudeErrorDeg, 102.0);
  samples.back().errDeg = 1.0;  // exactly 1 deg at the end is settled (and not an excursion)
  sail::fillRunMetrics(r, samples);
  EXPECT_TRUE(r.settled);
  EXPECT_DOUBLE_EQ(r.settlingTime, std::floor(100 * std::log(30.0)));
}

TEST(RunMetrics, EnergyDriftOnlyWhenMeaningfulAndWindowFromTheFirstSample) {
  auto samples = makeSamples();
  sail::RunSummary r;
  r.energyDriftMeaningful = false;  // a forced run: drift is not reported
  sail::fillRunMetrics(r, samples);
  EXPECT_EQ(r.energyDriftRel, 0.0);
  // A run that starts at t = 500 s (window from 500 + 0.8 * 500 = 900 s): 101 samples.
  std::vector<sail::RunSample> late(samples.begin() + 500, samples.end());
  for (auto& s : late) s.s1Speed = s.t < 900 ? 70.0 : 5.0;
  r.energyDriftMeaningful = true;
  sail::fillRunMetrics(r, late);
  EXPECT_NEAR(r.s1VelocityRms, 5.0, 1e-14);
  EXPECT_NEAR(r.energyDriftRel, (1 + 1e-3) / (1 + 5e-4) - 1, 1e-14);
  // No samples: nothing changes.
  sail::RunSummary empty;
  sail::fillRunMetrics(empty, {});
  EXPECT_EQ(empty.settlingTime, 0.0);
  EXPECT_EQ(empty.finalAttitudeErrorDeg, 0.0);
}

// Issue 25: pointing statistics of errors 1, 2, ..., 100 deg (in shuffled order): mean 50.5,
// RMS sqrt(338350 / 100), max 100, nearest-rank 95th percentile 95.
TEST(RunMetrics, PointingStatisticsOfAKnownSeries) {
  std::vector<sail::RunSample> samples;
  for (int k = 0; k < 100; ++k) {
    sail::RunSample s;
    s.t = k;
    s.errDeg = double((k * 37) % 100 + 1);  // a permutation of 1..100
    samples.push_back(s);
  }
  const sail::PointingStats p = sail::calcPointingStats(samples);
  EXPECT_EQ(p.samples, 100);
  EXPECT_NEAR(p.meanDeg, 50.5, 1e-12);
  EXPECT_NEAR(p.rmsDeg, std::sqrt(3383.5), 1e-12);
  EXPECT_EQ(p.maxDeg, 100.0);
  EXPECT_EQ(p.p95Deg, 95.0);
  EXPECT_EQ(sail::calcPointingStats({}).samples, 0);
}

}  // namespace
