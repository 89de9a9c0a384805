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

}  // namespace

Plan preparePlan(const StudyFile& study, const std::string& studyDirIn) {
  const fs::path studyDir = fs::absolute(studyDirIn).lexically_normal();
  const fs::path studyFileDir = fs::absolute(fs::path(study.path)).parent_path();
  const fs::path scenarioDir = fs::path(study.scenarioPath).parent_path();
  const std::string scenarioText = readText(study.scenarioPath);

  YAML::Node base;
  try {
    base = YAML::Load(scenarioText);
  } catch (const YAML::Exception& e) {
    throw sail::InputError(study.scenarioPath + ": not valid YAML: " + e.what());
  }
  if (!base.IsMap()) throw sail::InputError(study.scenarioPath + ": top level must be a mapping");
  for (const char* k : {"file", "sail"})
    if (base["model"] && base["model"][k])
      base["model"][k] = absoluteFrom(scenarioDir, base["model"][k].as<std::string>());

  auto applyScenarioValue = [&](YAML::Node& node, const std::string& key, const std::string& yaml) {
    YAML::Node v = YAML::Load(yaml);
    if ((key == "model.sail" || key == "model.file") && v.IsScalar())
      v = YAML::Node(absoluteFrom(studyFileDir, v.as<std::string>()));
    if (key == "model.cache_dir" && v.IsScalar())
      v = YAML::Node(absoluteFrom(studyFileDir, v.as<std::string>()));
    setDotted(node, splitDots(key), v);
  };

  // Fixed overrides (sail keys are applied to the sail below).
  std::vector<std::pair<std::string, std::string>> sailSet;
  bool cacheSet = false, seedSet = false;
  for (const auto& [k, v] : study.set) {
    if (isSailKey(k)) sailSet.push_back({k, v});
    else applyScenarioValue(base, k, v);
    cacheSet |= k == "model.cache_dir";
    seedSet |= k == "sensors.seed";
  }
  if (!cacheSet) setDotted(base, {"model", "cache_dir"}, YAML::Node((studyDir / "cache").string()));
  if (!study.keepFull) {
    setDotted(base, {"output", "states"}, YAML::Node(false));
    setDotted(base, {"output", "plots"}, YAML::Node(false));
  }

  // Grid axes; the base scenario's controller list is an implicit first axis.
  std::vector<GridAxis> grid = study.grid;
  bool gridControllers = false;
  for (const auto& g : grid) gridControllers |= g.key == "controllers";
  if (!gridControllers) {
    GridAxis a{"controllers", {}};
    const YAML::Node c = base["controllers"];
    if (!c) a.values = {"attitude", "av1", "av2"};
    else if (c.IsScalar()) a.values = {c.Scalar()};
    else
      for (const auto& x : c) a.values.push_back(x.as<std::string>());
    if (a.values.size() > 1) grid.insert(grid.begin(), a);
    else base["controllers"] = YAML::Node(a.values.empty() ? "attitude" : a.values[0]);
  }
  for (const auto& g : grid) seedSet |= g.key == "sensors.seed";
  for (const auto& d : study.dispersions) seedSet |= d.key == "sensors.seed";

  bool usesSail = !sailSet.empty();
  for (const auto& g : grid) usesSail |= isSailKey(g.key);
  for (const auto& d : study.dispersions) usesSail |= isSailKey(d.key);
  std::string baseSailPath, baseSailText;
  YAML::Node baseSail;
  if (base["model"] && base["model"]["sail"]) {
    baseSailPath = base["model"]["sail"].as<std::string>();
    if (fs::exists(baseSailPath)) baseSailText = readText(baseSailPath);
  }
  if (usesSail) {
    if (baseSailText.empty())
      throw sail::InputError(study.path + ": sail.* keys need a base scenario with model.sail "
                             "(a sail description), not model.file");
    baseSail = YAML::Load(baseSailText);
    for (const auto& [k, v] : sailSet) setDotted(baseSail, sailParts(k), YAML::Load(v));
  }

  Plan plan;
  plan.studyDir = studyDir.string();
  // The fingerprint covers the content, not the comments or the layout: each file is hashed in
  // its canonical YAML form.
  plan.fingerprint = hex16(hashText(
      canonicalYaml(baseSailText), hashText(canonicalYaml(scenarioText), hashText(canonicalYaml(study.text)))));
  for (const auto& g : grid) plan.gridKeys.push_back(g.key);

  // A study folder belongs to one study file.
  fs::create_directories(studyDir);
  const fs::path fpFile = studyDir / "fingerprint";
  if (fs::exists(fpFile)) {
    std::string old = readText(fpFile.string());
    while (!old.empty() && (old.back() == '\n' || old.back() == ' ')) old.pop_back();
    if (old != plan.fingerprint)
      throw sail::InputError(
          studyDir.string() + " holds results of a different study (fingerprint " + old +
          ", this study file " + study.path + " with its base scenario and sail: " +
          plan.fingerprint + "); the study file, the base scenario or the sail changed since. "
          "Use another --out folder, or delete the folder to start over.");
  }

  plan.gridPoints = 1;
  for (const auto& g : grid) plan.gridPoints *= static_cast<int>(g.values.size());
  plan.samples = std::max(1, study.mcRuns);
  const int width = std::max(5, static_cast<int>(std::to_string(plan.gridPoints * plan.samples).size()));

  // Probe: the base with fixed overrides must be a valid scenario (study-level errors).
  ScenarioConfig probe;
  try {
    YAML::Node p = YAML::Clone(base);
    for (const auto& g : grid)
      if (!isSailKey(g.key)) applyScenarioValue(p, g.key, g.values[0]);
    if (usesSail) setDotted(p, {"model", "sail"}, YAML::Node(baseSailPath));
    probe = parseScenario(emit(p), study.scenarioPath + " (with the study's set and grid)",
                          scenarioDir.string());
  } catch (const std::invalid_argument& e) {
    throw sail::InputError(study.path + ": " + e.what());
  }
  plan.duration = probe.duration;
  plan.seriesInterval = study.seriesInterval > 0 ? study.seriesInterval : std::max(probe.outputInterval, probe.duration / 200.0);

  // Value columns in order: grid keys, then dispersed keys.
  std::vector<std::string> valueKeys;
  for (const auto& g : grid) valueKeys.push_back(g.key);
  for (const auto& d : study.dispersions) valueKeys.push_back(d.key);

  fs::create_directories(studyDir / "runs");
  for (int g = 0; g < plan.gridPoints; ++g) {
    // Mixed radix, last axis fastest.
    std::vector<int> idx(grid.size());
    int rest = g;
    for (int a = static_cast<int>(grid.size()) - 1; a >= 0; --a) {
      idx[a] = rest % static_cast<int>(grid[a].values.size());
      rest /= static_cast<int>(grid[a].values.size());
    }
    for (int m = 0; m < plan.samples; ++m) {
      PlannedRun run;
      run.index = g * plan.samples + m;
      run.gridPoint = g;
      run.sample = m;
      run.seed = deriveSeed(study.seed, static_cast<std::uint64_t>(study.paired ? m : run.index));
      char name[32];
      std::snprintf(name, sizeof name, "%0*d", width, run.index);
      run.dir = (studyDir / "runs" / name).string();

      YAML::Node node = YAML::Clone(base);
      YAML::Node sail = usesSail ? YAML::Clone(baseSail) : YAML::Node();
      for (size_t a = 0; a < grid.size(); ++a) {
        const std::string& text = grid[a].values[idx[a]];
        if (isSailKey(grid[a].key)) setDotted(sail, sailParts(grid[a].key), YAML::Load(text));
        else applyScenarioValue(node, grid[a].key, text);
        run.values.push_back({grid[a].key, valueFromYaml(text)});
      }
      if (!seedSet) setDotted(node, {"sensors", "seed"}, YAML::Node(std::to_string(run.seed)));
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
        else applyScenarioValue(node, d.key, v.yaml());
        run.values.push_back({d.key, v});
      }

      fs::create_directories(run.dir);
      std::string invalid;
      if (usesSail) {
        const std::string sailPath = run.dir + "/sail.yaml";
        // No run-specific text: identical sails must hash identically in the model cache.
        const std::string sailText = "# sail resolved by sail_sweep from " + baseSailPath + "\n" + emit(sail);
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
      if (!invalid.empty()) {
        // Name the offending value(s): the run's values whose key the message mentions.
        std::string vals;
        for (const auto& [k, v] : run.values) {
          const std::string leaf = isSailKey(k) ? k.substr(5) : k;
          if (invalid.find(leaf) != std::string::npos)
            vals += (vals.empty() ? "" : ", ") + k + " = " + v.yaml();
        }
        if (vals.empty())
          for (const auto& [k, v] : run.values) vals += (vals.empty() ? "" : ", ") + k + " = " + v.yaml();
        run.invalid = "invalid value in run " + std::to_string(run.index) + " (" + vals + "): " + invalid;
      }
      writeFileAtomically(scenPath, scenText);
      plan.runs.push_back(std::move(run));
    }
  }
  for (const auto& k : valueKeys) {
    const Value& v0 = plan.runs.front().values[&k - valueKeys.data()].second;
    if (v0.numbers.size() == 3)
      for (int i = 0; i < 3; ++i) plan.columns.push_back(k + "[" + std::to_string(i) + "]");
    else
      plan.columns.push_back(k);
  }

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
