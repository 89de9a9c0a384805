#pragma once
/// \file parallel_runs.h
/// The controllers of one scenario as parallel processes (HDF5 is not thread-safe in Debian's
/// build, so processes, not threads): each child is the running executable itself with the
/// same arguments plus `--set controllers=[<name>] --jobs 1 --no-render`, writing into
/// <out>/<name>/ exactly as a sequential run would, its console output in <out>/<name>/run.log.
/// The parent shows one progress line for all runs, forwards SIGINT/SIGTERM to the children,
/// reads their summary.json files back and draws the comparison figure.

#include <string>
#include <vector>

#include "sail/scenarios/scenario_config.h"
#include "sail/scenarios/scenario_runner.h"

namespace sail {

/// Number of processors available to this process (at least 1).
int availableCores();

/// A process started after one controller's run has completed (its process exited 0), in a job
/// slot that no run needs any more, while the other runs go on: the main job renders the frames
/// of one run this way during the last run instead of after it.
struct FollowUpTask {
  std::string controller;         ///< starts after this controller's run completed
  std::string label;              ///< shown in the progress line, e.g. "frames(av1)"
  std::string exe;                ///< the program
  std::vector<std::string> args;  ///< its arguments (without the program name)
  std::string log;                ///< its standard output and error go here
  int exitCode = -1;              ///< set: its exit code (128 + signal), -1 if it never started
};

/// Runs every controller of \p config as its own process, at most \p jobs at a time.
/// \p childArgs are the command-line arguments (without the program name) that select the
/// scenario and its overrides; `--out`, `--set controllers=[...]`, `--jobs 1` and
/// `--no-render` are appended. The model is prepared (exported into the cache) once, before
/// the children start. Returns the summaries in the order of config.controllers; a child that
/// died without a summary is reported as failed with the reason and its log file.
/// \p followUps (optional) are started as their runs complete, within the same \p jobs slots
/// (runs take precedence); a follow-up whose run did not complete never starts. SIGINT/SIGTERM
/// are forwarded to them too. Takes the lock of \p outDir (unless this process or its parent
/// holds it) and removes the earlier runs' joint outputs (removeJobOutputs) before the runs
/// start; a comparison figure that failed is added to \p failedOutputs.
std::vector<RunSummary> runControllersInParallel(const ScenarioConfig& config,
                                                 const std::string& outDir,
                                                 const std::vector<std::string>& childArgs,
                                                 int jobs,
                                                 std::vector<FollowUpTask>* followUps = nullptr,
                                                 std::vector<std::string>* failedOutputs = nullptr);

/// Reads a run's summary.json back (the fields of RunSummary it holds).
RunSummary readRunSummary(const std::string& runDir);

}  // namespace sail
