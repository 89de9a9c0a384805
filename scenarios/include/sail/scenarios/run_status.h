#pragma once
/// \file run_status.h
/// The outcome of a run (one name table) and the process-wide interrupt request that SIGINT,
/// SIGTERM or a test sets. Light header: no Simbody.

#include <stdexcept>
#include <string>

#include "sail/common/choices.h"
#include "sail/common/errors.h"

namespace sail {

/// Status of one run, as written to summary.json ("status").
enum class RunStatus {
  Running,      ///< "running": not finished (never published)
  Completed,    ///< "completed": reached simulation.duration_s
  Interrupted,  ///< "interrupted": stopped by SIGINT/SIGTERM (or requestInterrupt*)
  Failed,       ///< "failed": an error stopped it; summary.json "reason" says which
};

/// The names "running", "completed", "interrupted", "failed" (summary.json of a run, and
/// result.json of a study's run, which is completed or failed). Header-only, so that the
/// studies, which do not link the runner, name the same enum.
inline const ChoiceTable<RunStatus>& runStatuses() {
  static const ChoiceTable<RunStatus> t{{RunStatus::Running, "running"},
                                        {RunStatus::Completed, "completed"},
                                        {RunStatus::Interrupted, "interrupted"},
                                        {RunStatus::Failed, "failed"}};
  return t;
}
/// runStatuses().name(status).
inline const std::string& toString(RunStatus status) { return runStatuses().name(status); }
/// The inverse of toString; throws sail::InputError naming the valid names.
inline RunStatus parseRunStatus(const std::string& name) {
  return runStatuses().parse(name, "run status");
}

/// Thrown inside the integrator loop (by the Simulation's watch force, the output reporters or
/// the frame reporter) when an interrupt was requested; Simulation::advanceTo turns it into
/// RunStatus::Interrupted.
class RunInterrupted : public std::runtime_error {
 public:
  explicit RunInterrupted(double t);
  double time() const { return t_; }  ///< [s] simulated time at which it was noticed
 private:
  double t_;
};

/// True once SIGINT or SIGTERM was received while a scenario runs (runScenario installs the
/// handlers for its duration and restores the previous ones), or requestInterrupt() was called.
bool interruptRequested();
void requestInterrupt();
/// Clears the request and any requestInterruptAt() time.
void clearInterrupt();
/// Requests the interrupt as soon as a run's simulated time reaches \p t [s] (for tests: the
/// same path as a signal, reproducibly). The environment variable SAIL_INTERRUPT_AT_S does the
/// same for the command-line tools (read by runScenario).
void requestInterruptAt(double t);
/// Called by the run loop with the current simulated time: sets the request if a
/// requestInterruptAt() time was reached, and returns interruptRequested().
bool checkInterrupt(double t);

}  // namespace sail
