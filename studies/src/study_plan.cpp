// Run planning: grid expansion, dispersion draws, resolved scenario/sail files per run.
#include "sail/studies/study.h"

#include "sail/scenarios/run_output.h"
#include "sail/fem_export/sail_description.h"
#include "sail/scenarios/scenario_config.h"
#include "sail/common/yaml_checks.h"
#include "sail/common/errors.h"

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

namespace fs = std::filesystem;

namespace sail::study {
namespace {

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw sail::InputError(path + ": cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> splitDots(const std::string& key) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : key) {
    if (c == '.') parts.push_back(cur), cur.clear();
    else cur += c;
  }
  parts.push_back(cur);
  return parts;
}

YAML::Node getDotted(const YAML::Node& root, const std::vector<std::string>& parts) {
  YAML::Node cur = YAML::Clone(root);
  for (const auto& p : parts) {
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
    if (!cur[parts[i]] || !cur[parts[i]].IsMap()) cur[parts[i]] = YAML::Node(YAML::NodeType::Map);
    YAML::Node next = cur[parts[i]];
    cur.reset(next);
  }
  cur[parts.back()] = value;
}

bool isSailKey(const std::string& key) { return key.rfind("sail.", 0) == 0; }

std::vector<std::string> sailParts(const std::string& key) {
  return splitDots(key.substr(5));
}

std::vector<double> numbersOf(const YAML::Node& n) {
  std::vector<double> v;
  try {
    if (n && n.IsScalar()) v.push_back(n.as<double>());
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
  if (j.is_number()) v.numbers = {j.get<double>()};
  else if (j.is_array()) v.numbers = j.get<std::vector<double>>();
  else v.text = j.get<std::string>();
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
};

// The base scenario, with its model paths made absolute (relative to the scenario's folder).
YAML::Node loadBaseScenario(const StudyFile& study, const PlanBase& pb) {
  YAML::Node base;
  try {
    base = YAML::Load(pb.scenarioText);
  } catch (const YAML::Exception& e) {
    throw sail::InputError(study.scenarioPath + ": not valid YAML: " + e.what());
  }
  if (!base.IsMap()) throw sail::InputError(study.scenarioPath + ": top level must be a mapping");
  for (const char* k : {"file", "sail"})
    if (base["model"] && base["model"][k])
      base["model"][k] = absoluteFrom(pb.scenarioDir, base["model"][k].as<std::string>());
  return base;
}

// Fixed overrides (sail keys are kept for the sail, see loadBaseSail).
void applyFixedOverrides(const StudyFile& study, PlanBase& pb) {
  bool cacheSet = false;
  for (const auto& [k, v] : study.set) {
    if (isSailKey(k)) pb.sailSet.push_back({k, v});
    else applyScenarioValue(pb.base, k, v, pb.studyFileDir);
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
    if (!c) a.values = {"attitude", "av1", "av2"};
    else if (c.IsScalar()) a.values = {c.Scalar()};
    else
      for (const auto& x : c) a.values.push_back(x.as<std::string>());
    if (a.values.size() > 1) pb.grid.insert(pb.grid.begin(), a);
    else pb.base["controllers"] = YAML::Node(a.values.empty() ? "attitude" : a.values[0]);
  }
  for (const auto& g : pb.grid) pb.seedSet |= g.key == "sensors.seed";
  for (const auto& d : study.dispersions) pb.seedSet |= d.key == "sensors.seed";
}

// The base scenario's sail description, with the fixed sail.* overrides when any key varies it.
void loadBaseSail(const StudyFile& study, PlanBase& pb) {
  pb.usesSail = !pb.sailSet.empty();
  for (const auto& g : pb.grid) pb.usesSail |= isSailKey(g.key);
  for (const auto& d : study.dispersions) pb.usesSail |= isSailKey(d.key);
  if (pb.base["model"] && pb.base["model"]["sail"]) {
    pb.baseSailPath = pb.base["model"]["sail"].as<std::string>();
    if (fs::exists(pb.baseSailPath)) pb.baseSailText = readText(pb.baseSailPath);
  }
  if (pb.usesSail) {
    if (pb.baseSailText.empty())
      throw sail::InputError(study.path + ": sail.* keys need a base scenario with model.sail "
                             "(a sail description), not model.file");
    pb.baseSail = YAML::Load(pb.baseSailText);
    for (const auto& [k, v] : pb.sailSet) setDotted(pb.baseSail, sailParts(k), YAML::Load(v));
  }
}

PlanBase preparePlanBase(const StudyFile& study, const std::string& studyDirIn) {
  PlanBase pb;
  pb.studyDir = fs::absolute(studyDirIn).lexically_normal();
  pb.studyFileDir = fs::absolute(fs::path(study.path)).parent_path();
  pb.scenarioDir = fs::path(study.scenarioPath).parent_path();
  pb.scenarioText = readText(study.scenarioPath);
  pb.base = loadBaseScenario(study, pb);
  applyFixedOverrides(study, pb);
  addGridAxes(study, pb);
  loadBaseSail(study, pb);
  return pb;
}

// A study folder belongs to one study file.
void checkFingerprint(const StudyFile& study, const fs::path& studyDir, const fs::path& fpFile,
                      const std::string& fingerprint) {
  if (!fs::exists(fpFile)) return;
  std::string old = readText(fpFile.string());
  while (!old.empty() && (old.back() == '\n' || old.back() == ' ')) old.pop_back();
  if (old != fingerprint)
    throw sail::InputError(
        studyDir.string() + " holds results of a different study (fingerprint " + old +
        ", this study file " + study.path + " with its base scenario and sail: " +
        fingerprint + "); the study file, the base scenario or the sail changed since. "
        "Use another --out folder, or delete the folder to start over.");
}

// Probe: the base with fixed overrides must be a valid scenario (study-level errors). Sets the
// plan's duration and series interval.
void probeBaseScenario(const StudyFile& study, const PlanBase& pb, Plan& plan) {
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
  plan.seriesInterval = study.seriesInterval > 0 ? study.seriesInterval : std::max(probe.outputInterval, probe.duration / 200.0);
}

// Sets the run's grid values, its seed and its dispersed values in its scenario and sail.
void applyRunValues(const StudyFile& study, const PlanBase& pb, const std::vector<int>& idx,
                    PlannedRun& run, YAML::Node& node, YAML::Node& sail) {
  const auto& grid = pb.grid;
  for (size_t a = 0; a < grid.size(); ++a) {
    const std::string& text = grid[a].values[idx[a]];
    if (isSailKey(grid[a].key)) setDotted(sail, sailParts(grid[a].key), YAML::Load(text));
    else applyScenarioValue(node, grid[a].key, text, pb.studyFileDir);
    run.values.push_back({grid[a].key, valueFromYaml(text)});
  }
  if (!pb.seedSet) setDotted(node, {"sensors", "seed"}, YAML::Node(std::to_string(run.seed)));
  for (const auto& d : study.dispersions) {
    const bool sk = isSailKey(d.key);
    std::vector<double> baseVal = numbersOf(sk ? getDotted(sail, sailParts(d.key))
                                               : getDotted(node, splitDots(d.key)));
    if (baseVal.empty() && d.kind == Dispersion::Kind::Rotation) {
      if (d.key == "sun.direction_I") baseVal = {0, 0, 1};
      else if (d.key == "attitude.target_euler_deg") baseVal = {60, -60, -45};
      else baseVal = {0, 0, 0};
    }
    if ((d.meanFromBase || d.relative) && d.kind != Dispersion::Kind::Rotation &&
        d.kind != Dispersion::Kind::Choice && static_cast<int>(baseVal.size()) != d.dim)
      throw sail::InputError(study.path + ": key 'monte_carlo.dispersions." + d.key +
                             "': the base scenario/sail has no numeric value for it (" +
                             std::to_string(d.dim) + " number(s)); give 'mean'");
    const Value v = draw(d, run.seed, baseVal);
    if (sk) setDotted(sail, sailParts(d.key), YAML::Load(v.yaml()));
    else applyScenarioValue(node, d.key, v.yaml(), pb.studyFileDir);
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

// Writes the run folder's sail.yaml (when a sail key is used) and scenario.yaml; a run whose
// resolved files do not parse is marked invalid (why) rather than refused.
void writeRunFiles(const StudyFile& study, const PlanBase& pb, PlannedRun& run, YAML::Node& node,
                   const YAML::Node& sail) {
  fs::create_directories(run.dir);
  std::string invalid;
  if (pb.usesSail) {
    const std::string sailPath = run.dir + "/sail.yaml";
    // No run-specific text: identical sails must hash identically in the model cache.
    const std::string sailText = "# sail resolved by sail_sweep from " + pb.baseSailPath + "\n" + emit(sail);
    try {
      parseSailDescription(sailText, sailPath);
    } catch (const std::exception& e) {
      invalid = e.what();
    }
    writeFileAtomically(sailPath, sailText);
    setDotted(node, {"model", "sail"}, YAML::Node(sailPath));
  }
  const std::string scenPath = run.dir + "/scenario.yaml";
  const std::string scenText = "# run " + std::to_string(run.index) + " of study '" +
                               study.name + "', seed " + std::to_string(run.seed) +
                               "; rerun alone: sail_run " + scenPath + "\n" + emit(node);
  if (invalid.empty()) {
    try {
      parseScenario(scenText, scenPath, run.dir);
    } catch (const std::exception& e) {
      invalid = e.what();
    }
  }
  if (!invalid.empty()) run.invalid = invalidRunMessage(run, invalid);
  writeFileAtomically(scenPath, scenText);
}

// One run: grid point g (mixed radix, last axis fastest), sample m.
PlannedRun planRun(const StudyFile& study, const PlanBase& pb, const Plan& plan, int g, int m,
                   int width) {
  const auto& grid = pb.grid;
  std::vector<int> idx(grid.size());
  int rest = g;
  for (int a = static_cast<int>(grid.size()) - 1; a >= 0; --a) {
    idx[a] = rest % static_cast<int>(grid[a].values.size());
    rest /= static_cast<int>(grid[a].values.size());
  }
  PlannedRun run;
  run.index = g * plan.samples + m;
  run.gridPoint = g;
  run.sample = m;
  run.seed = deriveSeed(study.seed, static_cast<std::uint64_t>(study.paired ? m : run.index));
  char name[32];
  std::snprintf(name, sizeof name, "%0*d", width, run.index);
  run.dir = (pb.studyDir / "runs" / name).string();

  YAML::Node node = YAML::Clone(pb.base);
  YAML::Node sail = pb.usesSail ? YAML::Clone(pb.baseSail) : YAML::Node();
  applyRunValues(study, pb, idx, run, node, sail);
  writeRunFiles(study, pb, run, node, sail);
  return run;
}

// plan.json: the plan with every run's folder, seed and values.
void writePlanJson(const StudyFile& study, const Plan& plan, const std::vector<std::string>& valueKeys,
                   const fs::path& studyDir) {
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

}  // namespace

Plan preparePlan(const StudyFile& study, const std::string& studyDirIn) {
  const PlanBase pb = preparePlanBase(study, studyDirIn);
  const fs::path& studyDir = pb.studyDir;

  Plan plan;
  plan.studyDir = studyDir.string();
  // The fingerprint covers the content, not the comments or the layout: each file is hashed in
  // its canonical YAML form.
  plan.fingerprint = hex16(hashText(
      canonicalYaml(pb.baseSailText), hashText(canonicalYaml(pb.scenarioText), hashText(canonicalYaml(study.text)))));
  for (const auto& g : pb.grid) plan.gridKeys.push_back(g.key);

  fs::create_directories(studyDir);
  const fs::path fpFile = studyDir / "fingerprint";
  checkFingerprint(study, studyDir, fpFile, plan.fingerprint);

  plan.gridPoints = 1;
  for (const auto& g : pb.grid) plan.gridPoints *= static_cast<int>(g.values.size());
  plan.samples = std::max(1, study.mcRuns);
  const int width = std::max(5, static_cast<int>(std::to_string(plan.gridPoints * plan.samples).size()));

  probeBaseScenario(study, pb, plan);

  // Value columns in order: grid keys, then dispersed keys.
  std::vector<std::string> valueKeys;
  for (const auto& g : pb.grid) valueKeys.push_back(g.key);
  for (const auto& d : study.dispersions) valueKeys.push_back(d.key);

  fs::create_directories(studyDir / "runs");
  for (int g = 0; g < plan.gridPoints; ++g)
    for (int m = 0; m < plan.samples; ++m) plan.runs.push_back(planRun(study, pb, plan, g, m, width));
  for (const auto& k : valueKeys) {
    const Value& v0 = plan.runs.front().values[&k - valueKeys.data()].second;
    if (v0.numbers.size() == 3)
      for (int i = 0; i < 3; ++i) plan.columns.push_back(k + "[" + std::to_string(i) + "]");
    else
      plan.columns.push_back(k);
  }

  writePlanJson(study, plan, valueKeys, studyDir);
  writeFileAtomically((studyDir / "study.yaml").string(), study.text);
  if (!fs::exists(fpFile)) writeFileAtomically(fpFile.string(), plan.fingerprint + "\n");
  return plan;
}

Plan readPlan(const std::string& studyDirIn) {
  const fs::path studyDir = fs::absolute(studyDirIn).lexically_normal();
  const fs::path pf = studyDir / "plan.json";
  if (!fs::exists(pf))
    throw sail::InputError(studyDir.string() + ": not a study folder (no plan.json)");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(readText(pf.string()));
  } catch (const std::exception& e) {
    throw sail::InputError(pf.string() + ": " + e.what());
  }
  Plan p;
  p.studyDir = studyDir.string();
  p.fingerprint = j.at("fingerprint").get<std::string>();
  p.gridPoints = j.at("grid_points").get<int>();
  p.samples = j.at("samples").get<int>();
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
  return p;
}

}  // namespace sail::study
