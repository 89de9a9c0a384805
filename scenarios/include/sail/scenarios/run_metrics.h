#pragma once
/// \file run_metrics.h
/// The summary metrics of one run (summary.json) computed from the samples the runner records
/// at the output interval. A separate function so that tests can feed it synthetic samples
/// with known settling time, RMS and energy drift.

#include <vector>

#include "sail/scenarios/scenario_runner.h"

namespace sail {

/// One output sample of a run.
struct RunSample {
  double t = 0;        ///< [s] simulated time
  double errDeg = 0;   ///< [deg] principal angle of the attitude error q_e = q_d^-1 q
  double b1Speed = 0;  ///< [m/s] magnitude of the elastic b1-tip velocity
  double s1Speed = 0;  ///< [m/s] magnitude of the elastic s1 velocity
  double energy = 0;   ///< [J] rigid kinetic + modal kinetic + strain
};

/// Fills, from \p samples (time ascending), r.finalAttitudeErrorDeg (last sample), r.settled
/// (the last sample's error is at most 1 deg), r.settlingTime (time of the last sample whose
/// error exceeds 1 deg, 0 if none; NaN when not settled), r.b1TipVelocityRms and
/// r.s1VelocityRms (RMS over the samples with t >= t0 + 0.8 (t_end - t0)) and, only when
/// r.energyDriftMeaningful, r.energyDriftRel = (E_end - E_0)/E_0. No samples: r unchanged.
void fillRunMetrics(RunSummary& r, const std::vector<RunSample>& samples);

/// Fills r.faultOutcome (summary.json `fault_outcome`) for a run whose first fault acts at
/// \p faultTime [s]: with W = (t_end - faultTime) / 5, the elastic b1-tip speed RMS over
/// [faultTime, faultTime + W] and over [t_end - W, t_end]; `damps` when the latter is below half
/// the former; `reaches_target` when the final principal error is below kFaultTargetToleranceDeg;
/// the largest error after the fault. Fewer than two samples after the fault: unset.
void fillFaultOutcome(RunSummary& r, const std::vector<RunSample>& samples, double faultTime);

/// Mean, RMS, maximum and 95th percentile (nearest rank) of the samples' errDeg (summary.json
/// "pointing_error_deg"). No samples: all zero.
PointingStats calcPointingStats(const std::vector<RunSample>& samples);

}  // namespace sail
