#pragma once
/// \file checkpoint.h
/// Checkpoints of a sail_run run (docs/checkpoints.md): the full Simbody State at a restart
/// point plus the run's bookkeeping, written as `checkpoint.json` into the run folder, and the
/// refusals of `sail_run --resume`.
///
/// A restart point is a controller update time t_k, taken just before the update (the State
/// the integrator reached at t_k, the update still to come): a resumed run starts a fresh
/// integrator there with the predicted step size of the original one, fires the update at t_k
/// exactly as the original run did, and continues bit for bit (docs/checkpoints.md explains
/// why). Runs without a controller get restart points from a do-nothing periodic event every
/// output.checkpoint_interval_s.
///
/// Format: JSON, every double as a C99 hexadecimal float string ("0x1.921fb54442d18p+1", also
/// "nan", "inf"), so that the values read back are the bits that were written. The file is
/// written atomically (temporary name, then rename): a reader sees the previous checkpoint or
/// the new one, never a torn one. The file carries the checksum of its own content (entry
/// "checksum": bytesChecksum() of the compact JSON text of the document without that entry,
/// keys sorted, so that the file's layout does not matter, its content does): a changed or
/// damaged checkpoint is refused.

#include <Simbody.h>

#include <string>
#include <vector>

#include "sail/scenarios/run_metrics.h"
#include "sail/scenarios/scenario_config.h"
#include "sail/scenarios/scenario_runner.h"
#include "sail/scenarios/simulation.h"

namespace sail {

/// Version of the checkpoint.json layout written. 2: the content checksum ("checksum") and the
/// scenario's name ("scenario"). readCheckpoint also reads version 1 (no checksum: its content
/// cannot be verified; Checkpoint::verified is false) and refuses every other version.
inline constexpr int kCheckpointFormatVersion = 2;

/// One discrete variable of the State that a checkpoint restores: its place, its value type
/// ("Vec8", "Vector", "Real", "int", "bool", "Vec3") and its values.
struct SavedDiscreteVariable {
  int subsystem = 0;
  int index = 0;
  std::string type;
  std::vector<double> values;
};

/// The State's variables: time, q, u, z and every discrete variable of a run-time stage
/// (above Stage::Instance). Model/Instance-stage variables are the System's configuration,
/// rebuilt identically from the same scenario and model (the checksums guarantee it); their
/// place and type are recorded and checked.
struct SavedState {
  double time = 0;
  std::vector<double> q, u, z;
  std::vector<SavedDiscreteVariable> discrete;
  /// "subsystem:index:type" of every configuration variable (not restored, checked).
  std::vector<std::string> configuration;
};

/// Copies \p state's variables (Stage::Topology or later). Throws std::logic_error naming the
/// variable if a run-time discrete variable has a type the checkpoint cannot store.
SavedState saveState(const SimTK::State& state);

/// The same into \p saved, which saveState() filled from a State of the same System before:
/// only the values are copied (no type names looked up), for a copy at every restart point.
void updateSavedState(const SimTK::State& state, SavedState& saved);

/// Writes \p saved into \p state, a State of the same System (e.g. from realizeTopology()).
/// Throws sail::InputError (naming \p source and what differs) if the sizes, the places
/// or the types do not match.
void restoreState(const SavedState& saved, SimTK::State& state, const std::string& source);

/// Everything a resumed run needs.
struct Checkpoint {
  int formatVersion = kCheckpointFormatVersion;  ///< as read (written: always the current one)
  /// Read back: the file's content checksum matched (false only for a version 1 file, which
  /// has none).
  bool verified = true;
  std::string controller;        ///< the run's name (summary.json "controller", the folder's)
  std::string scenarioName;      ///< the scenario's name ("" in a version 1 file)
  std::string scenarioChecksum;  ///< scenarioChecksum() of the resolved scenario
  std::string modelFile;         ///< the model file the run used
  std::string modelChecksum;     ///< fileChecksum() of it
  SavedState state;              ///< at the restart point (before the update at that time)
  double nextStepSize = 0;       ///< [s] the integrator's predicted next step there
  // --- bookkeeping ---
  int csvRows = 0;                 ///< rows of timeseries.csv written before the restart point
  int stateRows = 0;               ///< rows of states.h5 written before it
  std::vector<RunSample> samples;  ///< the summary's samples so far (one per CSV row)
  VaneRateStats vaneStats;         ///< vane-rate statistics before the update at that time
  RunStatistics statistics;        ///< integrator statistics and wall times so far
  double wallTime = 0;             ///< [s] wall time of the run so far
  int resumes = 0;                 ///< times this run was resumed before
  double nextCheckpointTime = 0;   ///< [s] when the next periodic checkpoint is due
};

/// "fnv1a64:<hex>" of a canonical text of every field of \p c that a run depends on
/// (everything but the source file name and output-only options: plots, frames).
std::string scenarioChecksum(const ScenarioConfig& c);

/// Writes \p ck to \p path atomically. Throws sail::IoError naming the file and the
/// system's reason (the previous file is then unchanged).
void writeCheckpoint(const std::string& path, const Checkpoint& ck);

/// Reads \p path. Throws sail::InputError naming the file and the key for a missing or
/// malformed entry, another format version, or content that does not match the file's
/// checksum (both checksums in the message); sail::IoError if it cannot be read.
Checkpoint readCheckpoint(const std::string& path);

/// The file name of the checkpoint in a run folder.
inline constexpr const char* kCheckpointFile = "checkpoint.json";

}  // namespace sail
