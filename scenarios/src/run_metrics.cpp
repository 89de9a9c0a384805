#include "sail/scenarios/run_metrics.h"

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

}  // namespace sail
