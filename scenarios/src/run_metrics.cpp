#include "sail/scenarios/run_metrics.h"

#include <algorithm>
#include <cmath>

namespace sail {

void fillRunMetrics(RunSummary& r, const std::vector<RunSample>& samples) {
  if (samples.empty()) return;
  r.finalAttitudeErrorDeg = samples.back().errDeg;
  // Settled: within 1 deg at the end; the settling time is then the last time it was not
  // (0 if never). A run still off at its end has no settling time (null in summary.json).
  r.settled = samples.back().errDeg <= 1.0;
  r.settlingTime = 0;
  for (const auto& s : samples)
    if (s.errDeg > 1.0) r.settlingTime = s.t;
  if (!r.settled) r.settlingTime = std::nan("");
  const double tEnd = samples.back().t;
  const double tStart = samples.front().t + 0.8 * (tEnd - samples.front().t);
  double sb = 0, ss = 0;
  int n = 0;
  for (const auto& s : samples)
    if (s.t >= tStart) sb += s.b1Speed * s.b1Speed, ss += s.s1Speed * s.s1Speed, ++n;
  if (n > 0) r.b1TipVelocityRms = std::sqrt(sb / n), r.s1VelocityRms = std::sqrt(ss / n);
  if (r.energyDriftMeaningful && std::abs(samples.front().energy) > 0)
    r.energyDriftRel = (samples.back().energy - samples.front().energy) / samples.front().energy;
}

namespace {
double rmsB1(const std::vector<RunSample>& samples, double t0, double t1) {
  double sum = 0;
  int n = 0;
  for (const auto& s : samples)
    if (s.t >= t0 && s.t <= t1) sum += s.b1Speed * s.b1Speed, ++n;
  return n > 0 ? std::sqrt(sum / n) : 0.0;
}
}  // namespace

void fillFaultOutcome(RunSummary& r, const std::vector<RunSample>& samples, double faultTime) {
  r.faultOutcome.reset();
  int after = 0;
  double peak = 0;
  for (const auto& s : samples)
    if (s.t >= faultTime) ++after, peak = std::max(peak, s.errDeg);
  if (after < 2) return;
  FaultOutcome f;
  f.faultTime = faultTime;
  const double tEnd = samples.back().t, w = (tEnd - faultTime) / 5.0;
  f.finalErrorDeg = samples.back().errDeg;
  f.reachesTarget = f.finalErrorDeg < kFaultTargetToleranceDeg;
  f.peakErrorAfterFaultDeg = peak;
  f.vibrationRmsAfterFault = rmsB1(samples, faultTime, faultTime + w);
  f.vibrationRmsEnd = rmsB1(samples, tEnd - w, tEnd);
  f.damps = f.vibrationRmsEnd < 0.5 * f.vibrationRmsAfterFault;
  r.faultOutcome = f;
}

PointingStats calcPointingStats(const std::vector<RunSample>& samples) {
  PointingStats p;
  p.samples = static_cast<int>(samples.size());
  if (samples.empty()) return p;
  std::vector<double> e;
  e.reserve(samples.size());
  double sum = 0, sq = 0;
  for (const RunSample& s : samples) {
    e.push_back(s.errDeg);
    sum += s.errDeg;
    sq += s.errDeg * s.errDeg;
  }
  const double n = static_cast<double>(e.size());
  p.meanDeg = sum / n;
  p.rmsDeg = std::sqrt(sq / n);
  std::sort(e.begin(), e.end());
  p.maxDeg = e.back();
  // Nearest rank: the smallest value with at least 95 % of the samples at or below it.
  const auto rank = static_cast<std::size_t>(std::ceil(0.95 * n));
  p.p95Deg = e[std::max<std::size_t>(rank, 1) - 1];
  return p;
}

}  // namespace sail
