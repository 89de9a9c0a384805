// Run planning: grid expansion, dispersion draws, resolved scenario/sail files per run.
#include <sys/statvfs.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "sail/common/checksum.h"
#include "sail/common/errors.h"
#include "sail/common/names.h"
#include "sail/common/yaml_checks.h"
#include "sail/fem_export/sail_description.h"
#include "sail/scenarios/run_output.h"
#include "sail/scenarios/scenario_config.h"
#include "sail/studies/study.h"

namespace fs = std::filesystem;

namespace sail::study {
namespace {

// A file the user named: missing is bad input (exit 2), unreadable an I/O error.
std::string readUserFile(const std::string& path) {
  if (!fs::is_regular_file(path))
    throw sail::InputError(path + ": cannot open file (no such file)");
  return sail::readText(path);
}

std::vector<std::string> splitDots(const std::string& key) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : key) {
    if (c == '.')
      parts.push_back(cur), cur.clear();
    else
      cur += c;
  }
  parts.push_back(cur);
  return parts;
}

// A part that indexes a list ("faults.0.time_s"): its index, or -1.
long listIndex(const YAML::Node& n, const std::string& part) {
  if (!n.IsSequence() || part.empty() || part.size() > 9) return -1;
  for (char c : part)
    if (c < '0' || c > '9') return -1;
  return std::stol(part);
}

YAML::Node getDotted(const YAML::Node& root, const std::vector<std::string>& parts) {
  YAML::Node cur = YAML::Clone(root);
  for (const auto& p : parts) {
    if (const long i = listIndex(cur, p); i >= 0) {
      if (static_cast<size_t>(i) >= cur.size()) return YAML::Node(YAML::NodeType::Undefined);
      YAML::Node next = cur[static_cast<size_t>(i)];
      cur.reset(next);
      continue;
    }
    if (!cur.IsMap() || !cur[p]) return YAML::Node(YAML::NodeType::Undefined);
    YAML::Node next = cur[p];
    cur.reset(next);
  }
  return cur;
}

void setDotted(YAML::Node& root, const std::vector<std::string>& parts, const YAML::Node& value) {
  YAML::Node cur;
  cur.reset(root);
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    // An entry of a list that exists (the study checks it: requireFaultEntry).
    if (const long k = listIndex(cur, parts[i]); k >= 0 && static_cast<size_t>(k) < cur.size()) {
      YAML::Node next = cur[static_cast<size_t>(k)];
      cur.reset(next);
      continue;
    }
    // A list is descended into when the next part indexes it (faults.0.time_s).
    const bool list =
        cur[parts[i]] && cur[parts[i]].IsSequence() && listIndex(cur[parts[i]], parts[i + 1]) >= 0;
    if (!list && (!cur[parts[i]] || !cur[parts[i]].IsMap()))
      cur[parts[i]] = YAML::Node(YAML::NodeType::Map);
    YAML::Node next = cur[parts[i]];
    cur.reset(next);
  }
  cur[parts.back()] = value;
}

bool isSailKey(const std::string& key) { return key.rfind("sail.", 0) == 0; }

std::vector<std::string> sailParts(const std::string& key) { return splitDots(key.substr(5)); }

std::vector<double> numbersOf(const YAML::Node& n) {
  std::vector<double> v;
  try {
    if (n && n.IsScalar())
      v.push_back(n.as<double>());
    else if (n && n.IsSequence())
      for (const auto& x : n) v.push_back(x.as<double>());
  } catch (const YAML::Exception&) {
    v.clear();
  }
  return v;
}

std::string hex16(std::uint64_t h) {
  char b[20];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}

std::string emit(const YAML::Node& n) {
  YAML::Emitter e;
  e << n;
  return std::string(e.c_str()) + "\n";
}

// Resolves a path value given in a study (relative to the study file's folder).
std::string absoluteFrom(const fs::path& dir, const std::string& p) {
  const fs::path fp(p);
  return (fp.is_absolute() ? fp : dir / fp).lexically_normal().string();
}

nlohmann::json valueJson(const Value& v) {
  if (!v.numbers.empty()) {
    if (v.numbers.size() == 1) return v.numbers[0];
    return v.numbers;
  }
  return v.text;
}

Value valueFromJson(const nlohmann::json& j) {
  Value v;
  if (j.is_number())
    v.numbers = {j.get<double>()};
  else if (j.is_array())
    v.numbers = j.get<std::vector<double>>();
  else
    v.text = j.get<std::string>();
  return v;
}

Value valueFromYaml(const std::string& text) {
  Value v;
  const YAML::Node n = YAML::Load(text);
  const std::vector<double> nums = numbersOf(n);
  if (!nums.empty() && (n.IsSequence() ? nums.size() == n.size() : true) && !n.IsMap())
    v.numbers = nums;
  else
    v.text = text;
  return v;
}

// Sets a scenario key given in the study (a YAML text); model paths are relative to the study
// file's folder.
void applyScenarioValue(YAML::Node& node, const std::string& key, const std::string& yaml,
                        const fs::path& studyFileDir) {
  YAML::Node v = YAML::Load(yaml);
  if ((key == "model.sail" || key == "model.file") && v.IsScalar())
    v = YAML::Node(absoluteFrom(studyFileDir, v.as<std::string>()));
  if (key == "model.cache_dir" && v.IsScalar())
    v = YAML::Node(absoluteFrom(studyFileDir, v.as<std::string>()));
  setDotted(node, splitDots(key), v);
}

}  // namespace

// What every run of the study starts from: the base scenario with the study's fixed overrides,
// the grid axes and the base sail.
struct PlanBase {
  fs::path studyDir, studyFileDir, scenarioDir;
  std::string scenarioText;
  YAML::Node base;
  std::vector<std::pair<std::string, std::string>> sailSet;  // fixed sail.* overrides
  bool seedSet = false;                                      // the study sets sensors.seed
  std::vector<GridAxis> grid;
  bool usesSail = false;
  std::string baseSailPath, baseSailText;
  YAML::Node baseSail;
  // From the probe of the base scenario (for the size estimate).
  double outputInterval = 1;
  int modes = 0;
  bool writeStates = false, plots = false;
};

namespace {

// The base scenario, with its model paths made absolute (relative to the scenario's folder).
YAML::Node loadBaseScenario(const StudyFile& study, const PlanBase& pb) {
  YAML::Node base;
  try {
    base = YAML::Load(pb.scenarioText);
  } catch (const YAML::Exception& e) {
    throw sail::InputError(study.scenarioPath + ": not valid YAML: " + e.what());
  }
  // The runs' scenario files are emitted from this node: a key given twice in the base would
  // silently lose its second value there.
  checkYamlDuplicateKeys(pb.scenarioText, study.scenarioPath);
  if (!base.IsMap()) throw sail::InputError(study.scenarioPath + ": top level must be a mapping");
  // cache_dir too: a path in a scenario file is relative to the file (docs/scenarios.md).
  for (const char* k : {"file", "sail", "cache_dir"})
    if (base["model"] && base["model"][k] && base["model"][k].IsScalar())
      base["model"][k] = absoluteFrom(pb.scenarioDir, base["model"][k].as<std::string>());
  return base;
}

// Fixed overrides (sail keys are kept for the sail, see loadBaseSail).
void applyFixedOverrides(const StudyFile& study, PlanBase& pb) {
  bool cacheSet = false;
  for (const auto& [k, v] : study.set) {
    if (isSailKey(k))
      pb.sailSet.push_back({k, v});
    else
      applyScenarioValue(pb.base, k, v, pb.studyFileDir);
    cacheSet |= k == "model.cache_dir";
    pb.seedSet |= k == "sensors.seed";
  }
  if (!cacheSet)
    setDotted(pb.base, {"model", "cache_dir"}, YAML::Node((pb.studyDir / "cache").string()));
  if (!study.keepFull) {
    setDotted(pb.base, {"output", "states"}, YAML::Node(false));
    setDotted(pb.base, {"output", "plots"}, YAML::Node(false));
  }
}

// Grid axes; the base scenario's controller list is an implicit first axis.
void addGridAxes(const StudyFile& study, PlanBase& pb) {
  pb.grid = study.grid;
  bool gridControllers = false;
  for (const auto& g : pb.grid) gridControllers |= g.key == "controllers";
  if (!gridControllers) {
    GridAxis a{"controllers", {}};
    const YAML::Node c = pb.base["controllers"];
    if (!c)
      a.values = {"attitude", "av1", "av2"};
    else if (c.IsScalar())
      a.values = {c.Scalar()};
    else
      for (const auto& x : c) a.values.push_back(x.IsScalar() ? x.Scalar() : "?");
    if (a.values.size() > 1)
      pb.grid.insert(pb.grid.begin(), a);
    else
      pb.base["controllers"] = YAML::Node(a.values.empty() ? "attitude" : a.values[0]);
  }
  for (const auto& g : pb.grid) pb.seedSet |= g.key == "sensors.seed";
  for (const auto& d : study.dispersions) pb.seedSet |= d.key == "sensors.seed";
}

// The base scenario's sail description, with the fixed sail.* overrides when any key varies it.
void loadBaseSail(const StudyFile& study, PlanBase& pb) {
  pb.usesSail = !pb.sailSet.empty();
  for (const auto& g : pb.grid) pb.usesSail |= isSailKey(g.key);
  for (const auto& d : study.dispersions) pb.usesSail |= isSailKey(d.key);
  if (pb.base["model"] && pb.base["model"]["sail"] && pb.base["model"]["sail"].IsScalar()) {
    pb.baseSailPath = pb.base["model"]["sail"].as<std::string>();
    if (fs::exists(pb.baseSailPath)) pb.baseSailText = readUserFile(pb.baseSailPath);
  }
  if (pb.usesSail) {
    if (pb.baseSailText.empty())
      throw sail::InputError(study.path +
                             ": sail.* keys need a base scenario with model.sail "
                             "(a sail description), not model.file");
    try {
      pb.baseSail = YAML::Load(pb.baseSailText);
    } catch (const YAML::Exception& e) {
      throw sail::InputError(pb.baseSailPath + ": not valid YAML: " + e.what());
    }
    checkYamlDuplicateKeys(pb.baseSailText, pb.baseSailPath);
    for (const auto& [k, v] : pb.sailSet) setDotted(pb.baseSail, sailParts(k), YAML::Load(v));
  }
}

std::shared_ptr<PlanBase> preparePlanBase(const StudyFile& study, const std::string& studyDirIn) {
  auto pb = std::make_shared<PlanBase>();
  pb->studyDir = fs::absolute(studyDirIn).lexically_normal();
  pb->studyFileDir = fs::absolute(fs::path(study.path)).parent_path();
  pb->scenarioDir = fs::path(study.scenarioPath).parent_path();
  pb->scenarioText = readUserFile(study.scenarioPath);
  pb->base = loadBaseScenario(study, *pb);
  applyFixedOverrides(study, *pb);
  addGridAxes(study, *pb);
  loadBaseSail(study, *pb);
  return pb;
}

// --- the model and sail files the runs use ------------------------------------------------------

constexpr const char* kModelFile = "model file";
constexpr const char* kSailFile = "sail file";

std::string contentChecksum(const std::string& kind, const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return "absent";
  if (!fs::is_regular_file(path, ec)) return "not a regular file";
  // A sail description counts by its content (comments and layout do not), as in the model
  // cache's key; a model file by its bytes.
  if (kind == kSailFile) return sail::bytesChecksum(canonicalYaml(readUserFile(path)));
  return sail::fileChecksum(path);
}

void addInput(std::vector<InputFile>& v, const std::string& kind, const std::string& path) {
  for (const auto& f : v)
    if (f.kind == kind && f.path == path) return;
  v.push_back({kind, path, contentChecksum(kind, path)});
}

// model.file / model.sail of the base (after `set`), of every grid value and choice dispersion
// of those keys; the base sail of sail.* keys is the base's model.sail.
std::vector<InputFile> inputFiles(const StudyFile& study, const PlanBase& pb) {
  std::vector<InputFile> v;
  const auto kindOf = [](const std::string& key) {
    return key == "model.file" ? kModelFile : kSailFile;
  };
  if (const YAML::Node m = pb.base["model"]) {
    if (m["file"] && m["file"].IsScalar()) addInput(v, kModelFile, m["file"].Scalar());
    if (m["sail"] && m["sail"].IsScalar()) addInput(v, kSailFile, m["sail"].Scalar());
  }
  const auto addValue = [&](const std::string& key, const std::string& text) {
    YAML::Node n;
    try {
      n = YAML::Load(text);
    } catch (const YAML::Exception&) {
      return;
    }
    if (n.IsScalar()) addInput(v, kindOf(key), absoluteFrom(pb.studyFileDir, n.Scalar()));
  };
  for (const auto& g : pb.grid)
    if (g.key == "model.file" || g.key == "model.sail")
      for (const auto& t : g.values) addValue(g.key, t);
  for (const auto& d : study.dispersions)
    if ((d.key == "model.file" || d.key == "model.sail") && d.kind == Dispersion::Kind::Choice)
      for (const auto& t : d.choices) addValue(d.key, t);
  return v;
}

nlohmann::json inputsJson(const std::vector<InputFile>& inputs) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& f : inputs)
    j.push_back({{"kind", f.kind}, {"path", f.path}, {"checksum", f.checksum}});
  return j;
}

std::vector<InputFile> readInputsJson(const fs::path& file) {
  std::vector<InputFile> v;
  try {
    for (const auto& e : nlohmann::json::parse(readUserFile(file.string())))
      v.push_back({e.at("kind").get<std::string>(), e.at("path").get<std::string>(),
                   e.at("checksum").get<std::string>()});
  } catch (const nlohmann::json::exception& e) {
    throw sail::InputError(file.string() + ": unreadable (" + e.what() +
                           "); it records the checksums of the study's model and sail files");
  }
  return v;
}

// Throws if a recorded input's content differs from \p now's.
void compareInputs(const fs::path& studyDir, const std::vector<InputFile>& recorded,
                   const std::vector<InputFile>& now) {
  for (const auto& r : recorded)
    for (const auto& n : now) {
      if (n.kind != r.kind || n.path != r.path || n.checksum == r.checksum) continue;
      throw sail::InputError(
          studyDir.string() + ": the " + r.kind + " " + oneLine(r.path) +
          " changed since this study folder was made (content checksum " + r.checksum + " then, " +
          n.checksum +
          " now): the runs done so far used the old file, and runs "
          "made now would be presented beside them as if only the study's values differed. "
          "Restore the file, or use another --out folder (or delete the folder to start over).");
    }
}

// A study folder belongs to one study file, base scenario and sail (fingerprint) and to one
// content of each model and sail file (inputs.json). Reads only.
void checkStudyFolder(const StudyFile& study, const Plan& plan) {
  const fs::path studyDir = plan.studyDir;
  // The files first: their message names the file (the base sail is in both).
  const fs::path inputs = studyDir / "inputs.json";
  if (fs::exists(inputs)) compareInputs(studyDir, readInputsJson(inputs), plan.inputs);
  const fs::path fpFile = studyDir / "fingerprint";
  if (fs::exists(fpFile)) {
    std::string old = readUserFile(fpFile.string());
    while (!old.empty() && (old.back() == '\n' || old.back() == ' ')) old.pop_back();
    if (old != plan.fingerprint)
      throw sail::InputError(studyDir.string() +
                             " holds results of a different study (fingerprint " + old +
                             ", this study file " + study.path +
                             " with its base scenario and sail: " + plan.fingerprint +
                             "); the study file, the base scenario or the sail changed since. "
                             "Use another --out folder, or delete the folder to start over.");
  }
}

// --- size of the plan
// -----------------------------------------------------------------------------

// Disk one run folder takes, in allocated bytes (4 KiB blocks), measured on 2026-12-16 on runs of
// the paper maneuver (6 and 20 modes, 100 s and 1000 s, keep: summary and full; docs/
// monte_carlo.md, "Size of a study"): three folders and five small files of one block each
// (scenario.yaml, run.log, result.json, out/<controller>/summary.json, the lock), sail.yaml when
// a sail key is used, series.csv by its rows (56 columns, 830 bytes a row; its comments and
// last block about one block more); with keep: full also timeseries.csv (830 bytes a row),
// states.h5 (25 kB, then 96 bytes a row and 20 per mode and row) and the run's figure (up to
// 350 kB). The estimates were within 3 % of the measured folders (84.1 kB against 81.9 kB,
// 1.25 MB against 1.24 MB).
constexpr double kBlock = 4096;
constexpr double kRunFixedBytes = 8 * kBlock;
constexpr double kSailFileBytes = kBlock;
constexpr double kSeriesRowBytes = 830;
constexpr double kTimeseriesRowBytes = 830;
constexpr double kStatesFixedBytes = 25000;
constexpr double kStatesRowBytesBase = 96;
constexpr double kStatesRowBytesPerMode = 20;
constexpr double kPlotsBytes = 350000;

double estimateRunBytes(const StudyFile& study, const PlanBase& pb, const Plan& plan) {
  double b = kRunFixedBytes + (pb.usesSail ? kSailFileBytes : 0.0);
  const double seriesRows = std::floor(plan.duration / std::max(plan.seriesInterval, 1e-9)) + 2;
  b += seriesRows * kSeriesRowBytes + kBlock;
  if (study.keepFull) {
    const double rows = std::floor(plan.duration / std::max(pb.outputInterval, 1e-9)) + 1;
    b += rows * kTimeseriesRowBytes + kBlock;
    if (pb.writeStates)
      b += kStatesFixedBytes + rows * (kStatesRowBytesBase + kStatesRowBytesPerMode * pb.modes);
    if (pb.plots) b += kPlotsBytes;
  }
  return b;
}

}  // namespace

std::string bytesText(double b) {
  const char* units[] = {"bytes", "kB", "MB", "GB", "TB", "PB", "EB"};
  int u = 0;
  while (b >= 1000 && u < 6) b /= 1000, ++u;
  char buf[48];
  std::snprintf(buf, sizeof buf, u == 0 ? "%.0f %s" : "%.3g %s", b, units[u]);
  return buf;
}

namespace {

// The nearest existing folder of \p p (the study folder may not exist yet).
fs::path existingAncestor(fs::path p) {
  std::error_code ec;
  while (!p.empty() && !fs::exists(p, ec) && p != p.parent_path()) p = p.parent_path();
  return p.empty() ? fs::path(".") : p;
}

// Counts runs in 64 bits (three grid axes of 1300 values are 2.2e9 grid points) and refuses
// plans above the bound, or larger than the free disk space, before anything is expanded.
void checkPlanSize(const StudyFile& study, const PlanBase& pb, Plan& plan, const PlanOptions& opt) {
  std::int64_t gp = 1;
  bool overflow = false;
  std::string axes;
  for (const auto& g : pb.grid) {
    const auto n = static_cast<std::int64_t>(g.values.size());
    overflow |= __builtin_mul_overflow(gp, n, &gp);
    axes += (axes.empty() ? "" : " x ") + std::to_string(n);
  }
  plan.gridPoints = overflow ? std::numeric_limits<std::int64_t>::max() : gp;
  plan.samples = std::max(1, study.mcRuns);
  std::int64_t runs = 0;
  overflow |= __builtin_mul_overflow(plan.gridPoints, plan.samples, &runs);
  const double perRun = estimateRunBytes(study, pb, plan);
  const double runsD =
      overflow ? static_cast<double>(plan.gridPoints) * plan.samples : static_cast<double>(runs);
  const double total = runsD * perRun;
  plan.estimatedBytes =
      total >= 9.2e18 ? std::numeric_limits<std::int64_t>::max() : static_cast<std::int64_t>(total);
  const std::int64_t limit = opt.allowLarge ? kMaxRuns : kDefaultRunLimit;
  char runsText[64];
  std::snprintf(runsText, sizeof runsText, overflow ? "%.4g" : "%.0f", runsD);
  const std::string what =
      study.path + ": the plan has " + (axes.empty() ? std::string("1") : axes) + " grid point" +
      (axes.empty() || axes == "1" ? "" : "s") + " x " + std::to_string(plan.samples) + " sample" +
      (plan.samples == 1 ? "" : "s") + " = " + runsText +
      " runs, and the study folder would take about " + bytesText(total) + " of disk (about " +
      bytesText(perRun) + " per run with keep: " + (study.keepFull ? "full" : "summary") + ")";
  if (overflow || runs > limit) {
    if (!opt.allowLarge)
      throw sail::InputError(what + ": more than the limit of " + std::to_string(kDefaultRunLimit) +
                             " runs. Reduce the grid or monte_carlo.runs, or pass --allow-large "
                             "(up to " +
                             std::to_string(kMaxRuns) + " runs)");
    throw sail::InputError(what + ": more than " + std::to_string(kMaxRuns) +
                           " runs, the most sail_sweep plans, also with --allow-large. Reduce "
                           "the grid or monte_carlo.runs, or split the study");
  }
  // A new study folder must fit on its disk.
  if (!fs::exists(pb.studyDir / "fingerprint")) {
    const fs::path at = existingAncestor(pb.studyDir);
    struct statvfs sv {};
    if (::statvfs(at.c_str(), &sv) == 0) {
      const double avail = static_cast<double>(sv.f_bavail) * sv.f_frsize;
      if (total > avail)
        throw sail::InputError(what + ", but only " + bytesText(avail) +
                               " are free on the file "
                               "system of " +
                               at.string() +
                               ". Free space, choose another "
                               "--out, or reduce the study");
    }
  }
}

// Probe: the base with fixed overrides must be a valid scenario (study-level errors). Sets the
// plan's duration and series interval.
void probeBaseScenario(const StudyFile& study, PlanBase& pb, Plan& plan) {
  ScenarioConfig probe;
  try {
    YAML::Node p = YAML::Clone(pb.base);
    for (const auto& g : pb.grid)
      if (!isSailKey(g.key)) applyScenarioValue(p, g.key, g.values[0], pb.studyFileDir);
    if (pb.usesSail) setDotted(p, {"model", "sail"}, YAML::Node(pb.baseSailPath));
    probe = parseScenario(emit(p), study.scenarioPath + " (with the study's set and grid)",
                          pb.scenarioDir.string());
  } catch (const std::invalid_argument& e) {
    throw sail::InputError(study.path + ": " + e.what());
  }
  plan.duration = probe.duration;
  plan.seriesInterval = study.seriesInterval > 0
                            ? study.seriesInterval
                            : std::max(probe.outputInterval, probe.duration / 200.0);
  pb.outputInterval = probe.outputInterval;
  pb.modes = probe.modes;
  pb.writeStates = probe.writeStates;
  pb.plots = probe.plots;
}

// A dispersion of "faults.<i>.<field>" needs entry i in the run's faults list (from the base
// scenario, set: or grid:), else InputError naming the key.
void requireFaultEntry(const StudyFile& study, const YAML::Node& node, const std::string& key) {
  if (key.rfind("faults.", 0) != 0) return;
  const std::vector<std::string> parts = splitDots(key);
  const YAML::Node list = node["faults"];
  const long i = parts.size() == 3 && list ? listIndex(list, parts[1]) : -1;
  if (i < 0 || static_cast<size_t>(i) >= list.size() || !list[static_cast<size_t>(i)].IsMap())
    throw sail::InputError(study.path + ": key 'monte_carlo.dispersions." + key +
                           "': disperses a field of faults[" +
                           (parts.size() > 1 ? parts[1] : std::string("?")) +
                           "], but the scenario (with the study's set and grid) has no such "
                           "entry; give the faults list in set: or grid: (docs/monte_carlo.md)");
}

// Sets the run's grid values, its seed and its dispersed values in its scenario and sail.
void applyRunValues(const StudyFile& study, const PlanBase& pb, const std::vector<int>& idx,
                    PlannedRun& run, YAML::Node& node, YAML::Node& sail) {
  const auto& grid = pb.grid;
  for (size_t a = 0; a < grid.size(); ++a) {
    const std::string& text = grid[a].values[idx[a]];
    if (isSailKey(grid[a].key))
      setDotted(sail, sailParts(grid[a].key), YAML::Load(text));
    else
      applyScenarioValue(node, grid[a].key, text, pb.studyFileDir);
    run.values.push_back({grid[a].key, valueFromYaml(text)});
  }
  if (!pb.seedSet) setDotted(node, {"sensors", "seed"}, YAML::Node(std::to_string(run.seed)));
  for (const auto& d : study.dispersions) {
    const bool sk = isSailKey(d.key);
    requireFaultEntry(study, node, d.key);
    std::vector<double> baseVal =
        numbersOf(sk ? getDotted(sail, sailParts(d.key)) : getDotted(node, splitDots(d.key)));
    if (baseVal.empty() && d.kind == Dispersion::Kind::Rotation) {
      if (d.key == "sun.direction_I")
        baseVal = {0, 0, 1};
      else if (d.key == "attitude.target_euler_deg")
        baseVal = {60, -60, -45};
      else
        baseVal = {0, 0, 0};
    }
    if ((d.meanFromBase || d.relative) && d.kind != Dispersion::Kind::Rotation &&
        d.kind != Dispersion::Kind::Choice && static_cast<int>(baseVal.size()) != d.dim)
      throw sail::InputError(study.path + ": key 'monte_carlo.dispersions." + d.key +
                             "': the base scenario/sail has no numeric value for it (" +
                             std::to_string(d.dim) + " number(s)); give 'mean'");
    const Value v = draw(d, run.seed, baseVal);
    if (sk)
      setDotted(sail, sailParts(d.key), YAML::Load(v.yaml()));
    else
      applyScenarioValue(node, d.key, v.yaml(), pb.studyFileDir);
    run.values.push_back({d.key, v});
  }
}

// Names the offending value(s) of an invalid run: the run's values whose key the message
// mentions (all of them when it names none).
std::string invalidRunMessage(const PlannedRun& run, const std::string& invalid) {
  std::string vals;
  for (const auto& [k, v] : run.values) {
    const std::string leaf = isSailKey(k) ? k.substr(5) : k;
    if (invalid.find(leaf) != std::string::npos)
      vals += (vals.empty() ? "" : ", ") + k + " = " + v.yaml();
  }
  if (vals.empty())
    for (const auto& [k, v] : run.values) vals += (vals.empty() ? "" : ", ") + k + " = " + v.yaml();
  return "invalid value in run " + std::to_string(run.index) + " (" + vals + "): " + invalid;
}

// The texts of a run folder's files (sail.yaml only when a sail key is used).
struct RunFiles {
  std::string sailPath, sailText, scenarioPath, scenarioText;
};

RunFiles runFiles(const StudyFile& study, const PlanBase& pb, const PlannedRun& run,
                  YAML::Node& node, const YAML::Node& sail) {
  RunFiles f;
  if (pb.usesSail) {
    f.sailPath = run.dir + "/sail.yaml";
    // No run-specific text: identical sails must hash identically in the model cache. The
    // comment is one line whatever the path holds (oneLine): no text can become a YAML key.
    f.sailText =
        "# sail resolved by sail_sweep from " + oneLine(pb.baseSailPath) + "\n" + emit(sail);
    setDotted(node, {"model", "sail"}, YAML::Node(f.sailPath));
  }
  f.scenarioPath = run.dir + "/scenario.yaml";
  f.scenarioText = "# run " + std::to_string(run.index) + " of study '" + oneLine(study.name) +
                   "', seed " + std::to_string(run.seed) + "; rerun alone: sail_run " +
                   oneLine(f.scenarioPath) + "\n" + emit(node);
  return f;
}

// Why the run's resolved files are invalid ("" if they are valid): such a run is recorded as
// failed with that reason rather than refused.
std::string checkRunFiles(const PlannedRun& run, const RunFiles& f) {
  std::string invalid;
  if (!f.sailPath.empty()) {
    try {
      parseSailDescription(f.sailText, f.sailPath);
    } catch (const std::exception& e) {
      invalid = e.what();
    }
  }
  if (invalid.empty()) {
    try {
      parseScenario(f.scenarioText, f.scenarioPath,
                    fs::path(f.scenarioPath).parent_path().string());
    } catch (const std::exception& e) {
      invalid = e.what();
    }
  }
  return invalid.empty() ? "" : invalidRunMessage(run, invalid);
}

// One run: grid point g (mixed radix, last axis fastest), sample m; its scenario and sail nodes.
PlannedRun resolveRun(const StudyFile& study, const PlanBase& pb, const Plan& plan, std::int64_t g,
                      std::int64_t m, int width, YAML::Node& node, YAML::Node& sail) {
  const auto& grid = pb.grid;
  std::vector<int> idx(grid.size());
  std::int64_t rest = g;
  for (int a = static_cast<int>(grid.size()) - 1; a >= 0; --a) {
    const auto n = static_cast<std::int64_t>(grid[a].values.size());
    idx[a] = static_cast<int>(rest % n);
    rest /= n;
  }
  PlannedRun run;
  run.index = static_cast<int>(g * plan.samples + m);  // < kMaxRuns (checkPlanSize)
  run.gridPoint = static_cast<int>(g);
  run.sample = static_cast<int>(m);
  run.seed = deriveSeed(study.seed, static_cast<std::uint64_t>(study.paired ? m : run.index));
  char name[32];
  std::snprintf(name, sizeof name, "%0*d", width, run.index);
  run.dir = (pb.studyDir / "runs" / name).string();

  node = YAML::Clone(pb.base);
  sail = pb.usesSail ? YAML::Clone(pb.baseSail) : YAML::Node();
  applyRunValues(study, pb, idx, run, node, sail);
  return run;
}

int runNameWidth(const Plan& plan) {
  return std::max(5, static_cast<int>(std::to_string(plan.gridPoints * plan.samples).size()));
}

// plan.json: the plan with every run's folder, seed and values.
void writePlanJson(const StudyFile& study, const Plan& plan,
                   const std::vector<std::string>& valueKeys, const fs::path& studyDir) {
  nlohmann::json j;
  j["study"] = study.name;
  j["study_file"] = fs::absolute(study.path).string();
  j["fingerprint"] = plan.fingerprint;
  j["grid_points"] = plan.gridPoints;
  j["samples"] = plan.samples;
  j["grid_keys"] = plan.gridKeys;
  j["value_keys"] = valueKeys;
  j["columns"] = plan.columns;
  j["series_interval_s"] = plan.seriesInterval;
  j["duration_s"] = plan.duration;
  j["keep_full"] = study.keepFull;
  j["master_seed"] = study.seed;
  j["paired"] = study.paired;
  for (const auto& r : plan.runs) {
    nlohmann::json jr;
    jr["index"] = r.index;
    jr["grid_point"] = r.gridPoint;
    jr["sample"] = r.sample;
    jr["seed"] = r.seed;
    jr["dir"] = fs::path(r.dir).lexically_relative(studyDir).string();
    nlohmann::json vals = nlohmann::json::array();
    for (const auto& [k, v] : r.values) vals.push_back(valueJson(v));
    jr["values"] = vals;
    if (!r.invalid.empty()) jr["invalid"] = r.invalid;
    j["runs"].push_back(jr);
  }
  writeFileAtomically((studyDir / "plan.json").string(), j.dump(1) + "\n");
}

std::vector<std::string> valueKeysOf(const StudyFile& study, const PlanBase& pb) {
  std::vector<std::string> keys;
  for (const auto& g : pb.grid) keys.push_back(g.key);
  for (const auto& d : study.dispersions) keys.push_back(d.key);
  return keys;
}

}  // namespace

StudyLock::StudyLock(const std::string& studyDir)
    : sail::FolderLock(studyDir, ".sail_sweep.lock", "study folder",
                       "another sail_sweep plans, runs or submits this study; wait for it to "
                       "end or choose another --out") {}

Plan planStudy(const StudyFile& study, const std::string& studyDirIn, const PlanOptions& opt) {
  const std::shared_ptr<PlanBase> pb = preparePlanBase(study, studyDirIn);
  Plan plan;
  plan.studyDir = pb->studyDir.string();
  // The fingerprint covers the content, not the comments or the layout: each file is hashed in
  // its canonical YAML form.
  plan.fingerprint = hex16(
      hashText(canonicalYaml(pb->baseSailText),
               hashText(canonicalYaml(pb->scenarioText), hashText(canonicalYaml(study.text)))));
  plan.inputs = inputFiles(study, *pb);
  for (const auto& g : pb->grid) plan.gridKeys.push_back(g.key);
  checkStudyFolder(study, plan);

  probeBaseScenario(study, *pb, plan);
  checkPlanSize(study, *pb, plan, opt);  // before anything is expanded

  const int width = runNameWidth(plan);
  plan.runs.reserve(static_cast<size_t>(plan.gridPoints * plan.samples));
  for (std::int64_t g = 0; g < plan.gridPoints; ++g)
    for (std::int64_t m = 0; m < plan.samples; ++m) {
      YAML::Node node, sail;
      PlannedRun run = resolveRun(study, *pb, plan, g, m, width, node, sail);
      run.invalid = checkRunFiles(run, runFiles(study, *pb, run, node, sail));
      plan.runs.push_back(std::move(run));
    }
  // Value columns in order: grid keys, then dispersed keys (vectors: key[0..2]).
  const std::vector<std::string> valueKeys = valueKeysOf(study, *pb);
  for (size_t i = 0; i < valueKeys.size(); ++i) {
    const Value& v0 = plan.runs.front().values[i].second;
    if (v0.numbers.size() == 3)
      for (int c = 0; c < 3; ++c)
        plan.columns.push_back(valueKeys[i] + "[" + std::to_string(c) + "]");
    else
      plan.columns.push_back(valueKeys[i]);
  }
  plan.base = pb;
  return plan;
}

void writePlan(const StudyFile& study, const Plan& plan) {
  if (!plan.base) throw std::logic_error("writePlan needs a plan made by planStudy");
  const PlanBase& pb = *plan.base;
  const fs::path studyDir = plan.studyDir;
  checkStudyFolder(study, plan);  // again, now under the study folder's lock
  fs::create_directories(studyDir / "runs");
  const fs::path fpFile = studyDir / "fingerprint", inputsFile = studyDir / "inputs.json";
  const bool olderFolder = fs::exists(fpFile) && !fs::exists(inputsFile);
  if (!fs::exists(fpFile)) writeFileAtomically(fpFile.string(), plan.fingerprint + "\n");
  if (!fs::exists(inputsFile)) {
    if (olderFolder && !plan.inputs.empty())
      std::cerr << "note: " << inputsFile.string() << ": recording the content checksums of the "
                << "study's model and sail files from now on (this folder was made by an older "
                   "sail_sweep, which did not record them)\n";
    writeFileAtomically(inputsFile.string(), inputsJson(plan.inputs).dump(1) + "\n");
  }
  const int width = runNameWidth(plan);
  for (const PlannedRun& r : plan.runs) {
    YAML::Node node, sail;
    resolveRun(study, pb, plan, r.gridPoint, r.sample, width, node, sail);
    const RunFiles f = runFiles(study, pb, r, node, sail);
    fs::create_directories(r.dir);
    if (!f.sailPath.empty()) writeFileAtomically(f.sailPath, f.sailText);
    writeFileAtomically(f.scenarioPath, f.scenarioText);
  }
  writePlanJson(study, plan, valueKeysOf(study, pb), studyDir);
  writeFileAtomically((studyDir / "study.yaml").string(), study.text);
}

Plan preparePlan(const StudyFile& study, const std::string& studyDir, const PlanOptions& opt) {
  Plan plan = planStudy(study, studyDir, opt);
  const StudyLock lock(plan.studyDir);
  writePlan(study, plan);
  return plan;
}

void checkInputsUnchanged(const std::string& studyDirIn) {
  const fs::path studyDir = fs::absolute(studyDirIn).lexically_normal();
  const fs::path inputs = studyDir / "inputs.json";
  if (!fs::exists(inputs)) return;
  const std::vector<InputFile> recorded = readInputsJson(inputs);
  std::vector<InputFile> now;
  for (const auto& r : recorded) now.push_back({r.kind, r.path, contentChecksum(r.kind, r.path)});
  compareInputs(studyDir, recorded, now);
}

Plan readPlan(const std::string& studyDirIn) {
  const fs::path studyDir = fs::absolute(studyDirIn).lexically_normal();
  const fs::path pf = studyDir / "plan.json";
  if (!fs::exists(pf))
    throw sail::InputError(studyDir.string() + ": not a study folder (no plan.json)");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(readUserFile(pf.string()));
  } catch (const std::exception& e) {
    throw sail::InputError(pf.string() + ": " + e.what());
  }
  Plan p;
  p.studyDir = studyDir.string();
  p.fingerprint = j.at("fingerprint").get<std::string>();
  p.gridPoints = j.at("grid_points").get<std::int64_t>();
  p.samples = j.at("samples").get<std::int64_t>();
  p.gridKeys = j.at("grid_keys").get<std::vector<std::string>>();
  p.columns = j.at("columns").get<std::vector<std::string>>();
  p.seriesInterval = j.at("series_interval_s").get<double>();
  p.duration = j.at("duration_s").get<double>();
  const auto keys = j.at("value_keys").get<std::vector<std::string>>();
  for (const auto& jr : j.at("runs")) {
    PlannedRun r;
    r.index = jr.at("index").get<int>();
    r.gridPoint = jr.at("grid_point").get<int>();
    r.sample = jr.at("sample").get<int>();
    r.seed = jr.at("seed").get<std::uint64_t>();
    r.dir = (studyDir / jr.at("dir").get<std::string>()).string();
    const auto& vals = jr.at("values");
    for (size_t i = 0; i < keys.size() && i < vals.size(); ++i)
      r.values.push_back({keys[i], valueFromJson(vals[i])});
    if (jr.contains("invalid")) r.invalid = jr["invalid"].get<std::string>();
    p.runs.push_back(std::move(r));
  }
  if (fs::exists(studyDir / "inputs.json")) p.inputs = readInputsJson(studyDir / "inputs.json");
  return p;
}

}  // namespace sail::study
