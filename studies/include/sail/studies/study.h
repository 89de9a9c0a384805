#pragma once
/// \file study.h
/// Design studies: parameter grids and Monte Carlo dispersions over scenario and sail keys,
/// run as separate `sail_run` processes (locally on a process pool or as a Slurm job array),
/// collected into study.csv / study.json / plots. See docs/monte_carlo.md.

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "sail/common/folder_lock.h"
#include "sail/scenarios/run_status.h"

namespace sail::study {

// --- seeds and random numbers ----------------------------------------------------------------

/// SplitMix64 finaliser (a bijection on 64-bit integers with good avalanche).
std::uint64_t mix64(std::uint64_t x);
/// Seed of run (or sample) \p index of a study with master seed \p master.
std::uint64_t deriveSeed(std::uint64_t master, std::uint64_t index);
/// 64-bit FNV-1a of \p text (stable across platforms), used to give each key its own stream.
std::uint64_t hashText(const std::string& text, std::uint64_t h = 1469598103934665603ull);

/// A small, portable generator (SplitMix64 sequence) with its own uniform/normal draws, so a
/// study's samples do not depend on the standard library's distribution implementations.
class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next();
  double uniform();      ///< in [0, 1) with 53 random bits
  double uniformOpen();  ///< in (0, 1)
  double normal();       ///< standard normal (Box-Muller)
 private:
  std::uint64_t state_;
  bool haveSpare_ = false;
  double spare_ = 0;
};

// --- dispersions -----------------------------------------------------------------------------

/// One dispersion of a key. Scalars are drawn directly; 3-vectors per component (each
/// component from its own parameters) or, for `rotation`, as a rotation of exactly
/// \p angleDeg about a uniformly random axis (Euler-angle keys: the attitude is rotated;
/// direction keys: the direction is tilted by the angle in a uniformly random direction).
struct Dispersion {
  enum class Kind { Normal, Uniform, TruncatedNormal, Choice, Rotation };
  std::string key;  ///< dotted path (scenario key, or sail.<sail description path>)
  Kind kind = Kind::Normal;
  bool relative = false;      ///< value = base * draw (mean defaults to 1) instead of absolute
  bool meanFromBase = false;  ///< no `mean` given (absolute): the base value is the mean
  int dim = 1;                ///< 1 or 3 components
  Eigen::Vector3d mean{0, 0, 0}, stddev{0, 0, 0}, low{0, 0, 0}, high{0, 0, 0};
  std::vector<std::string> choices;  ///< YAML texts of the choice values
  double angleDeg = 0;               ///< rotation angle
  enum class VectorKind { None, Euler, Direction } vectorKind = VectorKind::None;
};

/// A drawn value: numbers (dim 1 or 3) or a YAML text (choice).
struct Value {
  std::vector<double> numbers;
  std::string text;          ///< set for choice values (the YAML text)
  std::string yaml() const;  ///< as YAML (numbers with 17 significant digits)
};

/// Draws \p d for a run with seed \p runSeed; \p base is the base value (numbers, may be empty
/// when the dispersion gives its own mean). Each key gets its own stream (runSeed, key hash).
Value draw(const Dispersion& d, std::uint64_t runSeed, const std::vector<double>& base);

/// Euler x1-x2-x3 (body-fixed, radians) <-> rotation matrix R = Rx(a) Ry(b) Rz(c).
Eigen::Matrix3d rotationFromEuler123(const Eigen::Vector3d& e);
Eigen::Vector3d euler123FromRotation(const Eigen::Matrix3d& R);
/// Angle [rad] of the rotation R_a^T R_b.
double rotationAngle(const Eigen::Matrix3d& Ra, const Eigen::Matrix3d& Rb);

// --- the study file --------------------------------------------------------------------------

struct GridAxis {
  std::string key;
  std::vector<std::string> values;  ///< YAML texts
};

/// Where a study's runs execute (sail_sweep --executor): child processes of sail_sweep
/// (Local, "local") or a Slurm job array (Slurm, "slurm").
enum class Executor { Local, Slurm };
inline const ChoiceTable<Executor>& executors() {
  static const ChoiceTable<Executor> t{{Executor::Local, "local"}, {Executor::Slurm, "slurm"}};
  return t;
}

struct SlurmOptions {
  int runsPerTask = 1;
  std::string partition, time, mem;  ///< empty: the cluster's defaults
  int throttle = 0;                  ///< max simultaneous array tasks (0: no limit)
};

struct StudyFile {
  std::string path;  ///< as given
  std::string text;  ///< file contents (fingerprinted)
  std::string name;
  std::string scenarioPath;                              ///< base scenario, absolute
  std::vector<std::pair<std::string, std::string>> set;  ///< fixed overrides (key, YAML text)
  std::vector<GridAxis> grid;                            ///< Cartesian product, first axis slowest
  int mcRuns = 0;  ///< 0: no Monte Carlo (one sample per grid point)
  std::uint64_t seed = 1;
  bool paired = true;  ///< seeds from the sample index: grid points share draws
  std::vector<Dispersion> dispersions;
  bool keepFull = false;      ///< keep: full
  double seriesInterval = 0;  ///< [s] decimated series step; 0: 1/200 of the duration
  SlurmOptions slurm;
};

/// Reads and validates a study file; throws sail::InputError (a std::invalid_argument) naming
/// the file, the key, the value and the valid range or values. Duplicate keys (at any depth,
/// e.g. `runs` twice in `monte_carlo` or a key twice in `grid`) are refused naming both lines;
/// `name` follows the scenario's folder-name rules (sail/common/names.h).
StudyFile loadStudy(const std::string& path);
StudyFile parseStudy(const std::string& text, const std::string& path);

// --- the plan --------------------------------------------------------------------------------

struct PlannedRun {
  int index = 0;  ///< < kMaxRuns: int is enough once the plan is accepted
  int gridPoint = 0;
  int sample = 0;
  std::uint64_t seed = 0;
  std::vector<std::pair<std::string, Value>> values;  ///< grid + dispersed values, in order
  std::string dir;                                    ///< absolute run folder
  std::string invalid;  ///< non-empty: the resolved scenario/sail is invalid (why)
};

/// A model or sail file the runs use (model.file / model.sail of the base scenario, of `set`,
/// of grid values and choice dispersions; the base of sail dispersions), with its content
/// checksum: "fnv1a64:..." of the file's bytes (model files) or of its canonical YAML (sail
/// files, so a comment does not count), or "absent" when the file does not exist.
struct InputFile {
  std::string kind;  ///< "model file" | "sail file"
  std::string path;  ///< absolute
  std::string checksum;
};

/// Plans with more runs are refused unless --allow-large (PlanOptions::allowLarge).
inline constexpr std::int64_t kDefaultRunLimit = 100000;
/// No plan has more runs, even with --allow-large (run indices are int; the plan is in memory).
inline constexpr std::int64_t kMaxRuns = 10000000;

struct PlanOptions {
  bool allowLarge = false;  ///< accept up to kMaxRuns runs instead of kDefaultRunLimit
};

struct PlanBase;  // internal: what every run starts from (study_plan.cpp)

struct Plan {
  std::string studyDir;         ///< absolute
  std::string fingerprint;      ///< hash of study text + base scenario + base sail (hex)
  std::int64_t gridPoints = 1;  ///< counted in 64 bits; <= kMaxRuns once accepted
  std::int64_t samples = 1;
  std::vector<InputFile> inputs;     ///< every model and sail file the runs use (inputs.json)
  std::int64_t estimatedBytes = 0;   ///< disk the study folder would take (estimate, see docs)
  std::vector<std::string> columns;  ///< value keys in CSV order (vectors: key[0..2])
  std::vector<std::string> gridKeys;
  double seriesInterval = 0;  ///< [s]
  double duration = 0;        ///< [s] of the base scenario (after set)
  std::vector<PlannedRun> runs;
  std::shared_ptr<const PlanBase> base;  ///< set by planStudy, needed by writePlan
};

/// Expands the study into runs in memory and checks it, writing nothing: refused
/// (sail::InputError, naming the file and what to change) are a plan of more than
/// kDefaultRunLimit runs without \p opt.allowLarge (more than kMaxRuns at all), one whose
/// estimated size exceeds the free space of a new study folder's file system, and an existing
/// study folder made from a different study file, base scenario or base sail (fingerprint) or
/// with a changed model or sail file (inputs.json, the message names the file). Counts are
/// computed in 64 bits before anything is expanded.
Plan planStudy(const StudyFile& study, const std::string& studyDir, const PlanOptions& opt = {});
/// Writes an accepted plan: fingerprint, inputs.json, every run folder's scenario.yaml (and
/// sail.yaml where a sail key is set), plan.json and a copy of the study file. The caller holds
/// the study folder's lock (StudyLock); the folder's fingerprint and inputs are checked again.
void writePlan(const StudyFile& study, const Plan& plan);
/// planStudy, then writePlan under the study folder's lock (for callers that do not run the
/// study themselves, e.g. tests). A study folder of the same study is reused (resume).
Plan preparePlan(const StudyFile& study, const std::string& studyDir, const PlanOptions& opt = {});
/// Checks the model and sail files recorded in \p studyDir's inputs.json against the files now
/// (a Slurm task runs long after the submission); throws sail::InputError naming the changed
/// file. A folder without inputs.json (made by an older sail_sweep) passes.
void checkInputsUnchanged(const std::string& studyDir);

/// The lock of a study folder ("<dir>/.sail_sweep.lock"), held by sail_sweep while it plans,
/// runs or submits a study: a second sail_sweep on the same folder gets sail::IoError
/// "study folder <dir> in use by pid N (...)". Creates the folder.
class StudyLock : public sail::FolderLock {
 public:
  explicit StudyLock(const std::string& studyDir);
};
/// "330 kB", "4.5 TB": a size as the messages print it (powers of 1000).
std::string bytesText(double bytes);
/// Reads plan.json of an existing study folder.
Plan readPlan(const std::string& studyDir);

// --- running ---------------------------------------------------------------------------------

/// The result of one run, stored as <run>/result.json when the run has finished (completed or
/// failed); a run without result.json is missing (never run, interrupted, or running), one
/// whose result.json cannot be read is unreadable (readResult says why).
struct RunResult {
  int index = -1;
  RunStatus status = RunStatus::Failed;  ///< Completed or Failed (result.json "status")
  std::string reason;
  double wallTime = 0;  ///< [s] of the sail_run process
  std::map<std::string, double> metrics;
};

/// The metrics of study.csv, in order (summary.json names).
const std::vector<std::string>& metricNames();

enum class ResultState { Missing, Ok, Unreadable };
/// Reads <runDir>/result.json. Unreadable: \p why (when given) names the file and the reason
/// (not valid JSON, a key missing or of the wrong type, an index of another run).
ResultState readResultFile(const std::string& runDir, int expectedIndex, RunResult& out,
                           std::string* why = nullptr);
/// True if <runDir>/result.json exists and reads (ResultState::Ok).
bool readResult(const std::string& runDir, RunResult& out);

/// A run being run by a live process, from its "running" marker (written when the run starts:
/// the host, and the pids and start times of the sail_sweep and sail_run processes).
struct BusyRun {
  int index = -1;
  std::string why;  ///< "run 17 (runs/00017) is being run by sail_run pid 4242 ..."
};
/// The runs of \p plan whose running marker belongs to a live process on this host, or to a
/// process on another host (which cannot be checked from here). A marker whose processes are
/// gone (killed, ended) is stale and does not count.
std::vector<BusyRun> busyRuns(const Plan& plan);
/// The same for one run: why it is busy, "" if it is not.
std::string runBusy(const Plan& plan, int index);

/// What a resume has to do: the runs to run, sample-major (see pendingRuns), without the busy
/// ones; the busy runs (skipped and reported); the runs whose result.json is unreadable (run
/// again).
struct PendingRuns {
  std::vector<int> runs;
  std::vector<BusyRun> busy;
  std::vector<std::string> unreadable;  ///< "run 3: <file>: <reason>"
};
PendingRuns findPendingRuns(const Plan& plan, bool retryFailed);

/// Runs \p runs (indices into the plan) on \p jobs processes; prints one progress line.
/// Returns the number of runs that failed. Stops early (returns -1) on SIGINT/SIGTERM; runs
/// interrupted then have no result and run again on resume.
int runLocal(const Plan& plan, const std::vector<int>& runs, int jobs, bool keepFull,
             bool quiet = false);
/// Runs one run synchronously (for Slurm array tasks). SIGINT/SIGTERM are passed on to the
/// sail_run child (which is interrupted and has no result); stopRequested() then says so.
bool runOneBlocking(const Plan& plan, int index, bool keepFull);
/// True after runOneBlocking or runLocal received SIGINT/SIGTERM.
bool stopRequested();
/// Indices of runs without a result (and, with \p retryFailed, the failed ones), sample-major
/// (sample 0 at every grid point, then sample 1, ...): a partly run study stays paired, and the
/// runs sharing a sample's sail follow each other.
std::vector<int> pendingRuns(const Plan& plan, bool retryFailed);

/// Path of a tool beside the running executable (or the bare name, found on PATH).
std::string toolPath(const std::string& name);

// --- collection ------------------------------------------------------------------------------

struct Stats {
  int n = 0;
  double mean = 0, std = 0, min = 0, max = 0, p5 = 0, p50 = 0, p95 = 0;
};
/// Sample statistics; percentiles by linear interpolation between order statistics.
Stats computeStats(std::vector<double> x);
double percentile(std::vector<double> sortedX, double p);

struct CollectTimes {
  double read = 0, write = 0, plots = 0;  ///< [s]
};
/// Writes study.csv, study.json and (with \p plots) plots/ from the run folders. Returns the
/// number of runs with a result. A result.json that cannot be read gives the run the status
/// "unreadable" with the file and the reason (study.csv, study.json's "unreadable" list), each
/// also printed on stderr, and counts in \p unreadable. A figure that failed (gnuplot's error,
/// or an incomplete PNG on a full disk) is not published; after the other figures,
/// sail::IoError names each failed one (study.csv and study.json are written then). I/O
/// failures throw sail::IoError or std::filesystem::filesystem_error naming the file.
int collect(const std::string& studyDir, bool plots = true, CollectTimes* times = nullptr,
            int* unreadable = nullptr);

}  // namespace sail::study
