#pragma once
/// \file scenario_cli.h
/// The command line shared by sail_run and the scenario executables.

#include <string>

namespace sail {

struct ScenarioCliDefaults {
  /// The executable's name (in --help, --version and messages).
  std::string name = "sail_run";
  /// What the executable does (printed by --help after the usage).
  std::string description =
      "Runs the scenario file SCENARIO.yaml: one run per controller it lists.";
  /// A file in scenarios/configs/ that the executable runs (empty: the first positional
  /// argument is the scenario file, as for sail_run).
  std::string builtinScenario;
  /// After the runs, render frames of this controller's run with sail_render (empty: none).
  std::string renderController;
  /// After the runs, write the side-by-side video of all runs to <out>/comparison/
  /// (frames and comparison.mp4; sail::renderComparison of render/comparison.h).
  bool comparisonVideo = false;
  std::string usage =
      "sail_run SCENARIO.yaml [--out DIR] [--modes N] [--duration S] [--set key=value ...]\n       "
      "sail_run SCENARIO.yaml --resume OUT/CONTROLLER [same options as the run]";
};

/// Parses the arguments (sail::cli::Tool, docs/command_line.md), runs the scenario, prints where
/// the results are. Exit code 0 when every run completed or after --help / --version, 1 when
/// one failed or was interrupted, 2 for bad arguments or input.
int scenarioMain(int argc, char** argv, const ScenarioCliDefaults& defaults);

/// Folder holding the shipped scenario files: beside the source tree of the executable
/// (build/bin/../../scenarios/configs), or the installed share/sailsim/scenarios.
std::string findScenarioDir();

}  // namespace sail
