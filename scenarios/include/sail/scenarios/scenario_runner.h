#pragma once
/// \file scenario_runner.h
/// Runs a scenario: model (exported on demand and cached), Simbody system with the flexible
/// sail, one run per controller, outputs in <out>/<controller>/ (docs/theory.md section 8):
/// timeseries.csv, summary.json, states.h5, plots/, frames/.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "sail/controllers/vane_actuation.h"
#include "sail/modal_model/modal_model.h"
#include "sail/scenarios/model_cache.h"
#include "sail/scenarios/run_output.h"
#include "sail/scenarios/run_status.h"
#include "sail/scenarios/scenario_config.h"

namespace sail {

/// Statistics of the principal attitude error over every output sample of a run (summary.json
/// "pointing_error_deg"; calcPointingStats in run_metrics.h).
struct PointingStats {
  int samples = 0;
  double meanDeg = 0, rmsDeg = 0, maxDeg = 0, p95Deg = 0;  ///< [deg]
};

/// Outcome of one controller's run (also written to its summary.json).
/// What the integrator did in one run, and where the wall time went (summary.json
/// "integrator_statistics"; docs/performance.md explains how to read them).
struct RunStatistics {
  long stepsTaken = 0;         ///< successful integrator steps
  long stepsAttempted = 0;     ///< steps tried (taken + rejected)
  long errorTestFailures = 0;  ///< steps rejected by the error test
  long realizations = 0;       ///< State realizations by the integrator (derivative evaluations)
  long eventsHandled = 0;      ///< Simbody handleEvents calls (controller updates and restarts)
  long controllerUpdates = 0;  ///< controller updates
  double integrationWallTime = 0;  ///< [s] advancing the State, minus the three below
  double controlWallTime = 0;      ///< [s] controller updates
  double outputWallTime = 0;       ///< [s] recording rows, publishing the data files (not plots)
  double renderingWallTime = 0;    ///< [s] frames rendered during the run
};

/// Which of a run's modes the model file's mesh-convergence verdict (its optional /convergence
/// group, written by fem_export --convergence --out) judged converged: summary.json
/// "mode_convergence" (docs/scenarios.md).
struct ModeConvergenceSummary {
  std::vector<int> converged;     ///< 1-based numbers of the run's modes judged converged
  std::vector<int> notConverged;  ///< the others
  std::string source;             ///< the model file and what made the verdict
  std::string family;             ///< "straight" or "scalloped"
  std::vector<double> levels;     ///< mesh parameter per level (divisions or element size [m])
  std::string criterion;          ///< the rule, as the file states it
};

/// The verdict on the first \p modes modes of \p model (read from \p modelFile); std::nullopt
/// when the model carries none.
std::optional<ModeConvergenceSummary> summarizeModeConvergence(const ModalModel& model, int modes,
                                                               const std::string& modelFile);

/// [deg] a faulty run "reaches the target" when its final principal error is below this.
inline constexpr double kFaultTargetToleranceDeg = 0.1;

/// How a run with faults ended (fillFaultOutcome, run_metrics.h; summary.json `fault_outcome`).
struct FaultOutcome {
  double faultTime = 0;               ///< [s] the first fault's time
  double finalErrorDeg = 0;           ///< [deg] principal attitude error at the end
  bool reachesTarget = false;         ///< finalErrorDeg < kFaultTargetToleranceDeg
  double peakErrorAfterFaultDeg = 0;  ///< [deg] largest error after the fault
  double vibrationRmsAfterFault = 0;  ///< [m/s] b1-tip elastic speed RMS, first fifth after it
  double vibrationRmsEnd = 0;         ///< [m/s] the same over the last fifth of the run
  bool damps = false;                 ///< vibrationRmsEnd < 0.5 vibrationRmsAfterFault
};

struct RunSummary {
  std::string controller;                 ///< attitude | av1 | av2 | none
  RunStatus status = RunStatus::Running;  ///< completed | interrupted | failed at the end
  std::string reason;                     ///< why, when not completed
  std::string outDir;                     ///< <out>/<controller>
  int modes = 0;
  double simTime = 0;                ///< [s] simulated
  double wallTime = 0;               ///< [s]
  double finalAttitudeErrorDeg = 0;  ///< [deg] principal angle of q_e at the end
  double settlingTime = 0;           ///< [s] last time the principal error exceeded 1 deg
  bool settled = true;               ///< within 1 deg at the end (else settlingTime is NaN)
  double peakVaneRateDegS = 0;       ///< [deg/s] max rotation rate of a vane plane between commands
  double peakVaneAngleRateDegS = 0;  ///< [deg/s] max |d alpha|/dt (counts seam jumps)
  double meanVaneRateDegS = 0;       ///< [deg/s] mean over updates of the fastest vane's plane rate
  double b1TipVelocityRms = 0;       ///< [m/s] RMS elastic b1-tip velocity, last 20 % of the run
  double s1VelocityRms = 0;          ///< [m/s] RMS elastic s1 velocity, last 20 %
  double energyDriftRel = 0;         ///< [-] (E_end - E_0)/E_0, only for unforced runs
  bool energyDriftMeaningful = false;
  double kV = 0;                                         ///< [N s/m] tip-velocity gain used
  IntegratorType integrator = IntegratorType::RkMerson;  ///< the integrator the run used
  RunStatistics statistics;  ///< integrator statistics and wall-time split
  int resumes = 0;           ///< times the run was continued from a checkpoint
  std::optional<ModeConvergenceSummary> modeConvergence;  ///< when the model file has a verdict
  std::optional<FaultOutcome> faultOutcome;               ///< runs with faults (fillFaultOutcome)
  ActuationRecord actuation;  ///< travel, seam flips, limited times, work per vane
  PointingStats pointing;     ///< attitude error statistics over the output samples
};

/// prepareModelFile (the model cache): see model_cache.h.

/// Runs every controller of \p config, writing into \p outDir/<controller>/, plus a comparison
/// figure in \p outDir/plots/ when there are several. Before anything is written: the model is
/// prepared (cache), read and checked (modes, plausibility: sail::InputError), and \p outDir
/// is locked (sail::FolderInUseError "output folder <dir> in use by pid N"). Then the outputs of
/// the earlier runs in \p outDir that derive from all of them are removed (removeJobOutputs).
/// Each run is written into a temporary folder and published as a whole (completed,
/// interrupted or failed), so a reader never sees a mixture with an older result. A run
/// interrupted by SIGINT/SIGTERM stops the remaining runs too. Never throws for a failing run:
/// its summary says "failed". A comparison figure that failed is added to \p failedOutputs.
std::vector<RunSummary> runScenario(const ScenarioConfig& config, const std::string& outDir,
                                    std::vector<std::string>* failedOutputs = nullptr);

/// The figure overlaying the runs of \p results in \p outDir/plots/comparison.png (when plots
/// are on and there are at least two runs with a time series; else Skipped). Never throws.
FigureOutcome plotControllerComparison(const ScenarioConfig& config,
                                       const std::vector<RunSummary>& results,
                                       const std::string& outDir);

/// Removes what derives from all the runs of a job in \p outDir (`<outDir>/comparison/`, the
/// comparison video and its frames, and `<outDir>/plots/comparison.png`), noting it on stderr:
/// called when runs are (re)done there, before the first one is published, so that those
/// outputs never show other runs than the folders beside them. The caller holds the lock.
void removeJobOutputs(const std::string& outDir);

/// Removes <outDir>/plots if it is an empty folder (a skipped or failed comparison figure).
void removeEmptyPlotsFolder(const std::string& outDir);

/// Everything about the model that can be checked before a run starts (runScenario, and the
/// parent of parallel runs before it starts any process): model.modes against the file's
/// modes, the model's plausibility. Throws sail::InputError (the tools exit 2).
void checkRunnable(const ScenarioConfig& config, const ModalModel& model,
                   const std::string& modelFile);

class Simulation;

/// Extension points of runSingle() (the Python module uses them, python/src/py_simulation.cpp).
struct RunHooks {
  /// Called after the Simulation is built and before initialize(): add event handlers or
  /// reporters (e.g. a controller written in Python, with the Simulation built as "none").
  std::function<void(Simulation&)> configure;
  /// Called after every chunk of the run with the simulated time [s].
  std::function<void(double t)> progress;
  /// The run's name in summary.json, the CSV comment and the progress bar when not empty
  /// (e.g. "python"); the Simulation itself is built with runSingle's controller argument.
  std::string controllerLabel;
  /// No progress bar and no "FAILED" line on stderr (the caller reports).
  bool quiet = false;
};

/// One run of \p controller (std::nullopt: none) into \p outDir, exactly as
/// runScenario does it for each controller (same files, summary and plots), with \p hooks.
/// Never throws for a failing run: its summary says "failed" with the reason. Installs no
/// signal handlers (runScenario does).
RunSummary runSingle(const ScenarioConfig& config, const ModalModel& model,
                     const std::string& modelFile, const RunController& controller,
                     const std::string& outDir, const RunHooks& hooks = {});

/// Continues the interrupted run in \p runDir (a folder <out>/<controller> that runScenario
/// published with status "interrupted") from its checkpoint.json, for \p config, the same
/// scenario (with the same overrides) as the original run. Refuses (sail::InputError
/// naming the folder or file and the reason; nothing is written) a folder without summary.json
/// or checkpoint.json, a completed or failed run, a checkpoint of another scenario or model
/// file (checksums). Writes the continued run into a temporary folder and publishes it in place
/// of \p runDir when it completed, or when it was interrupted again at a later checkpoint; a
/// resume that fails leaves \p runDir as it was. Installs the SIGINT/SIGTERM handlers and
/// takes the lock of the parent folder as runScenario does. docs/checkpoints.md.
/// A checkpoint of a controller that is not built in (a Python controller's) is refused,
/// naming the way to resume it (the overload below, from Python).
RunSummary resumeRun(const ScenarioConfig& config, const std::string& runDir);

/// The same for a run made by runSingle() with \p controller and \p hooks (e.g. a controller
/// written in Python: \p controller std::nullopt, hooks.configure adds it, hooks.controllerLabel
/// is its name): the checkpoint must be of that name (else std::invalid_argument), the hooks
/// are used as runSingle uses them. \p modelFile: the model file of the original run ("": the
/// scenario's, prepareModelFile). Installs no signal handlers (like runSingle); takes the lock
/// of the parent folder. \p published (optional): set to whether the continued run replaced
/// \p runDir (false: a resume that failed or was interrupted before its next checkpoint, and
/// \p runDir is as it was).
RunSummary resumeRun(const ScenarioConfig& config, const std::string& runDir,
                     const RunController& controller, const RunHooks& hooks,
                     const std::string& modelFile = "", bool* published = nullptr);

/// Interrupts: see run_status.h (interruptRequested, requestInterrupt, requestInterruptAt).

}  // namespace sail
