// Study files: parsing and validation (docs/monte_carlo.md, "Study files").
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "sail/common/choices.h"
#include "sail/common/errors.h"
#include "sail/common/names.h"
#include "sail/common/yaml_checks.h"
#include "sail/studies/study.h"

namespace fs = std::filesystem;

namespace sail::study {
namespace {

std::string flowText(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  if (!n.IsDefined() || n.IsNull()) return "~";
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

std::string joinedList(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// Reports through InputChecker: "<file>: key '<key>' = <value> [<unit>]: <why>".
class StudyReader : public sail::InputChecker {
 public:
  explicit StudyReader(std::string source) : InputChecker(std::move(source)) {}
  void onlyKeys(const YAML::Node& n, const std::string& where,
                const std::vector<std::string>& valid) const {
    if (!n.IsMap())
      fail(where.empty() ? "<top level>" : where, "'" + flowText(n) + "'", "",
           "must be a mapping with keys " + joinedList(valid));
    for (const auto& kv : n) {
      const std::string k = keyName(kv.first, where);
      if (std::find(valid.begin(), valid.end(), k) == valid.end())
        fail(where.empty() ? k : where + "." + k, "unknown key (valid: " + joinedList(valid) + ")");
    }
  }
  // A mapping key: a plain name (a list or mapping as a key is refused, as in scenarios).
  std::string keyName(const YAML::Node& k, const std::string& where) const {
    if (!k.IsScalar())
      fail(where.empty() ? "<top level>" : where, "keys must be plain names; got '" + flowText(k) +
                                                      "' as a key at line " +
                                                      std::to_string(k.Mark().line + 1));
    return k.Scalar();
  }
  // A single value (not a list or mapping), as text.
  std::string text(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar())
      fail(key, "'" + flowText(n) + "'", "", "must be a single value, not a list or mapping");
    return n.Scalar();
  }
  // One of \p valid.
  std::string oneOf(const YAML::Node& n, const std::string& key,
                    const std::vector<std::string>& valid) const {
    const std::string v = n.IsScalar() ? n.Scalar() : flowText(n);
    if (!n.IsScalar() || std::find(valid.begin(), valid.end(), v) == valid.end())
      fail(key, "'" + v + "'", "", "not one of " + joinedList(valid) + didYouMean(v, valid));
    return v;
  }
  bool boolean(const YAML::Node& n, const std::string& key) const {
    if (n.IsScalar()) {
      try {
        return n.as<bool>();
      } catch (const YAML::Exception&) {
      }
    }
    fail(key, "'" + flowText(n) + "'", "", "not a boolean; valid values true, false");
  }
  double number(const YAML::Node& n, const std::string& key) const {
    try {
      const double v = n.as<double>();
      if (!std::isfinite(v)) fail(key, "'" + flowText(n) + "'", "", "not a finite number");
      return v;
    } catch (const YAML::Exception&) {
      fail(key, "'" + flowText(n) + "'", "", "not a number");
    }
  }
  long long integer(const YAML::Node& n, const std::string& key, long long lo, long long hi) const {
    long long v;
    try {
      v = n.as<long long>();
    } catch (const YAML::Exception&) {
      fail(key, "'" + flowText(n) + "'", "",
           "not an integer; valid range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    if (v < lo || v > hi)
      fail(key, std::to_string(v), "",
           "out of the valid range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v;
  }
  // A number or a list of 3 numbers, as a 3-vector (dim is set to 3 by a list).
  Eigen::Vector3d numberOrVec(const YAML::Node& n, const std::string& key, int& dim) const {
    if (n.IsSequence()) {
      if (n.size() != 3) fail(key, "must be a number or a list of 3 numbers");
      dim = 3;
      return {number(n[0], key + "[0]"), number(n[1], key + "[1]"), number(n[2], key + "[2]")};
    }
    const double v = number(n, key);
    return {v, v, v};
  }
};

// "faults.<i>.<field>" (a field of entry i of the scenario's faults list).
bool isFaultField(const std::string& key, const std::string& field) {
  if (key.rfind("faults.", 0) != 0) return false;
  const size_t dot = key.find('.', 7);
  if (dot == std::string::npos || dot == 7) return false;
  for (size_t i = 7; i < dot; ++i)
    if (key[i] < '0' || key[i] > '9') return false;
  return key.substr(dot + 1) == field;
}

bool isVectorKey(const std::string& key) {
  return key == "attitude.initial_euler_deg" || key == "attitude.target_euler_deg" ||
         key == "attitude.initial_rate_deg_s" || key == "sun.direction_I" ||
         isFaultField(key, "bias_deg");
}

// One dispersion's YAML node being read: checks which parameters its 'dist' needs or forbids.
struct DistNode {
  const StudyReader& r;
  const YAML::Node& n;
  const std::string& where;
  const std::string& dist;
  void require(const std::vector<std::string>& keys) const {
    for (const auto& k : keys)
      if (!n[k]) r.fail(where, "dist '" + dist + "' needs '" + k + "'");
  }
  void forbid(const std::vector<std::string>& keys) const {
    for (const auto& k : keys)
      if (n[k]) r.fail(where + "." + k, "not a parameter of dist '" + dist + "'");
  }
};

// The distributions of monte_carlo.dispersions.<key>.dist: one name table.
const ChoiceTable<Dispersion::Kind>& dispersionKinds() {
  static const ChoiceTable<Dispersion::Kind> t{
      {Dispersion::Kind::Normal, "normal"},
      {Dispersion::Kind::Uniform, "uniform"},
      {Dispersion::Kind::TruncatedNormal, "truncated_normal"},
      {Dispersion::Kind::Choice, "choice"},
      {Dispersion::Kind::Rotation, "rotation"}};
  return t;
}

void parseNormal(const DistNode& p, Dispersion& d, int& dim) {
  const StudyReader& r = p.r;
  const YAML::Node& n = p.n;
  const std::string& where = p.where;
  const bool normal =
      dispersionKinds().parse(p.dist, p.where + ".dist") == Dispersion::Kind::Normal;
  d.kind = normal ? Dispersion::Kind::Normal : Dispersion::Kind::TruncatedNormal;
  p.require({"std"});
  p.forbid({"values", "angle_deg"});
  if (normal)
    p.forbid({"low", "high"});
  else
    p.require({"low", "high"});
  d.stddev = r.numberOrVec(n["std"], where + ".std", dim);
  if (n["mean"]) {
    d.mean = r.numberOrVec(n["mean"], where + ".mean", dim);
  } else if (d.relative) {
    d.mean.setConstant(1.0);
  } else {
    d.meanFromBase = true;
  }
  if (!normal) {
    d.low = r.numberOrVec(n["low"], where + ".low", dim);
    d.high = r.numberOrVec(n["high"], where + ".high", dim);
  }
  for (int i = 0; i < 3; ++i)
    if (!(d.stddev[i] >= 0))
      r.fail(where + ".std", "value " + sail::formatNumber(d.stddev[i]) + " must be >= 0");
}

void parseUniform(const DistNode& p, Dispersion& d, int& dim) {
  d.kind = Dispersion::Kind::Uniform;
  p.require({"low", "high"});
  p.forbid({"mean", "std", "values", "angle_deg"});
  d.low = p.r.numberOrVec(p.n["low"], p.where + ".low", dim);
  d.high = p.r.numberOrVec(p.n["high"], p.where + ".high", dim);
}

void parseChoice(const DistNode& p, Dispersion& d) {
  d.kind = Dispersion::Kind::Choice;
  p.require({"values"});
  p.forbid({"mean", "std", "low", "high", "angle_deg", "relative"});
  if (!p.n["values"].IsSequence() || p.n["values"].size() == 0)
    p.r.fail(p.where + ".values", "must be a non-empty list");
  for (const auto& v : p.n["values"]) d.choices.push_back(flowText(v));
}

void parseRotation(const DistNode& p, const std::string& key, Dispersion& d) {
  d.kind = Dispersion::Kind::Rotation;
  p.require({"angle_deg"});
  p.forbid({"mean", "std", "low", "high", "values", "relative"});
  if (key == "sun.direction_I")
    d.vectorKind = Dispersion::VectorKind::Direction;
  else if (key.size() > 10 && key.compare(key.size() - 10, 10, "_euler_deg") == 0)
    d.vectorKind = Dispersion::VectorKind::Euler;
  else
    p.r.fail(p.where,
             "dist 'rotation' applies to Euler-angle keys (attitude.*_euler_deg) and "
             "directions (sun.direction_I), not to '" +
                 key + "'");
  d.angleDeg = p.r.number(p.n["angle_deg"], p.where + ".angle_deg");
  if (d.angleDeg < 0 || d.angleDeg > 180)
    p.r.fail(p.where + ".angle_deg", "value " + sail::formatNumber(d.angleDeg) +
                                         " deg is outside the valid range [0, 180] deg");
}

// The dimension of a numeric dispersion (vector keys are 3) and its [low, high] windows.
void checkNumericDispersion(const StudyReader& r, const std::string& where, const std::string& key,
                            Dispersion& d, int& dim) {
  if (isVectorKey(key)) {
    dim = 3;
  } else if (isFaultField(key, "angles_deg")) {  // (alpha1, alpha2), drawn independently
    if (dim == 3)
      r.fail(where, "'" + key + "' has 2 angles; give scalar parameters (they apply to both)");
    dim = 2;
  } else if (dim == 3)
    r.fail(where, "'" + key + "' is a scalar key; give scalar parameters");
  if (d.kind == Dispersion::Kind::Normal) return;
  for (int i = 0; i < dim; ++i) {
    if (!(d.low[i] <= d.high[i]))
      r.fail(where + ".low", "low " + sail::formatNumber(d.low[i]) + " exceeds high " +
                                 sail::formatNumber(d.high[i]));
    if (d.kind == Dispersion::Kind::TruncatedNormal && !d.meanFromBase) {
      // Keep rejection sampling cheap: the window must hold a reasonable probability.
      const double a = (d.low[i] - d.mean[i]) / std::max(d.stddev[i], 1e-300);
      const double b = (d.high[i] - d.mean[i]) / std::max(d.stddev[i], 1e-300);
      const double mass = 0.5 * (std::erfc(-b / std::sqrt(2.0)) - std::erfc(-a / std::sqrt(2.0)));
      if (!(mass > 1e-3))
        r.fail(where, "the truncation window [low, high] holds only " + sail::formatNumber(mass) +
                          " of the normal's probability (need > 0.001)");
    }
  }
}

Dispersion parseDispersion(const StudyReader& r, const std::string& key, const YAML::Node& n) {
  const std::string where = "monte_carlo.dispersions." + key;
  if (!n.IsMap())
    r.fail(where,
           "must be a mapping with 'dist' (normal, uniform, "
           "truncated_normal, choice, rotation) and its parameters");
  r.onlyKeys(n, where, {"dist", "mean", "std", "low", "high", "values", "angle_deg", "relative"});
  Dispersion d;
  d.key = key;
  const std::vector<std::string>& kDists = dispersionKinds().names();
  if (!n["dist"]) r.fail(where + ".dist", "missing: give one of " + joinedList(kDists));
  // Checked with "did you mean" by oneOf, then the enum: the name is kept for the messages.
  const std::string dist = r.oneOf(n["dist"], where + ".dist", kDists);
  const Dispersion::Kind kind = dispersionKinds().parse(dist, where + ".dist");
  const DistNode p{r, n, where, dist};
  if (n["relative"]) d.relative = r.boolean(n["relative"], where + ".relative");
  int dim = 1;
  switch (kind) {
    case Dispersion::Kind::Normal:
    case Dispersion::Kind::TruncatedNormal:
      parseNormal(p, d, dim);
      break;
    case Dispersion::Kind::Uniform:
      parseUniform(p, d, dim);
      break;
    case Dispersion::Kind::Choice:
      parseChoice(p, d);
      break;
    case Dispersion::Kind::Rotation:
      parseRotation(p, key, d);
      dim = 3;
      break;
  }
  if (d.kind != Dispersion::Kind::Choice && d.kind != Dispersion::Kind::Rotation)
    checkNumericDispersion(r, where, key, d, dim);
  d.dim = dim;
  return d;
}

void parseScenarioKey(const StudyReader& r, const YAML::Node& root, const std::string& path,
                      StudyFile& s) {
  if (!root["scenario"] || !root["scenario"].IsScalar())
    r.fail("scenario", "missing: give the base scenario file (relative to the study file)");
  const fs::path dir = fs::absolute(fs::path(path)).parent_path();
  const fs::path sp = r.text(root["scenario"], "scenario");
  s.scenarioPath = (sp.is_absolute() ? sp : (dir / sp)).lexically_normal().string();
  if (!fs::exists(s.scenarioPath))
    r.fail("scenario", "file '" + s.scenarioPath + "' does not exist");
}

void parseGrid(const StudyReader& r, const YAML::Node& n, StudyFile& s) {
  if (!n.IsMap()) r.fail("grid", "must be a mapping of dotted keys to lists of values");
  for (const auto& kv : n) {
    GridAxis a;
    a.key = r.keyName(kv.first, "grid");
    if (!kv.second.IsSequence() || kv.second.size() == 0)
      r.fail("grid." + a.key, "must be a non-empty list of values");
    for (const auto& v : kv.second) {
      const std::string t = flowText(v);
      // A value given twice would make two identical grid points (and a meaningless pairing).
      if (std::find(a.values.begin(), a.values.end(), t) != a.values.end())
        r.fail("grid." + a.key, "value '" + t + "' is listed twice; each value may appear once");
      a.values.push_back(t);
    }
    for (const auto& [k, v] : s.set)
      if (k == a.key)
        r.fail("grid." + a.key,
               "is also given in 'set' (the grid would replace it); give it in "
               "one place");
    s.grid.push_back(a);
  }
}

void parseMonteCarlo(const StudyReader& r, const YAML::Node& mc, StudyFile& s) {
  r.onlyKeys(mc, "monte_carlo", {"runs", "seed", "paired", "dispersions"});
  if (!mc["runs"]) r.fail("monte_carlo.runs", "missing: give the number of runs");
  s.mcRuns = static_cast<int>(r.integer(mc["runs"], "monte_carlo.runs", 1, 10000000));
  if (mc["seed"]) {
    try {
      const std::string t = mc["seed"].IsScalar() ? mc["seed"].Scalar() : "";
      if (t.empty() || t.find_first_not_of("0123456789") != std::string::npos)
        throw YAML::Exception(YAML::Mark(), "not an unsigned integer");
      s.seed = mc["seed"].as<std::uint64_t>();
    } catch (const YAML::Exception&) {
      r.fail("monte_carlo.seed", "'" + flowText(mc["seed"]) + "'", "",
             "not an integer; valid range [0, 2^64 - 1]");
    }
  }
  if (mc["paired"]) s.paired = r.boolean(mc["paired"], "monte_carlo.paired");
  if (const YAML::Node ds = mc["dispersions"]) {
    if (!ds.IsMap()) r.fail("monte_carlo.dispersions", "must be a mapping of keys");
    for (const auto& kv : ds) {
      const std::string key = r.keyName(kv.first, "monte_carlo.dispersions");
      for (const auto& [k, v] : s.set)
        if (k == key)
          r.fail("monte_carlo.dispersions." + key,
                 "is also given in 'set' (the draw would replace it); give it in one place");
      s.dispersions.push_back(parseDispersion(r, key, kv.second));
    }
  }
}

void parseSlurm(const StudyReader& r, const YAML::Node& n, StudyFile& s) {
  r.onlyKeys(n, "slurm", {"runs_per_task", "partition", "time", "mem", "throttle"});
  if (n["runs_per_task"])
    s.slurm.runsPerTask =
        static_cast<int>(r.integer(n["runs_per_task"], "slurm.runs_per_task", 1, 100000));
  if (n["throttle"])
    s.slurm.throttle = static_cast<int>(r.integer(n["throttle"], "slurm.throttle", 0, 100000));
  if (n["partition"]) s.slurm.partition = r.text(n["partition"], "slurm.partition");
  if (n["time"]) s.slurm.time = r.text(n["time"], "slurm.time");
  if (n["mem"]) s.slurm.mem = r.text(n["mem"], "slurm.mem");
}

}  // namespace

StudyFile parseStudy(const std::string& text, const std::string& path) {
  StudyReader r(path);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw sail::InputError(path + ": not valid YAML: " + e.what());
  }
  // yaml-cpp keeps the first of two equal keys silently (monte_carlo: {runs: 2, runs: 50} ran
  // 2 runs; a key listed twice in grid lost its second list): refused, naming both lines.
  checkYamlDuplicateKeys(text, path);
  if (!root.IsMap()) throw sail::InputError(path + ": top level must be a mapping");
  r.onlyKeys(
      root, "",
      {"name", "scenario", "set", "grid", "monte_carlo", "keep", "series_interval_s", "slurm"});
  StudyFile s;
  s.path = path;
  s.text = text;
  // The name is a folder name (out/<name>) and appears in every run's scenario file: the
  // scenario's rules (no '/', not '.' or '..', no control characters: a newline would start
  // a new line in the generated files).
  s.name = root["name"] ? r.text(root["name"], "name") : fs::path(path).stem().string();
  if (const std::string why = folderNameProblem(s.name); !why.empty())
    r.fail("name", "'" + oneLine(s.name) + "'", "",
           std::string(root["name"] ? "" : "(not given: the study file's name) ") + "must be " +
               kFolderNameRules + ": " + why);
  parseScenarioKey(r, root, path, s);
  if (const YAML::Node n = root["set"]) {
    if (!n.IsMap()) r.fail("set", "must be a mapping of dotted keys to values");
    for (const auto& kv : n) s.set.push_back({r.keyName(kv.first, "set"), flowText(kv.second)});
  }
  if (const YAML::Node n = root["grid"]) parseGrid(r, n, s);
  if (const YAML::Node mc = root["monte_carlo"]) parseMonteCarlo(r, mc, s);
  for (const auto& d : s.dispersions)
    for (const auto& g : s.grid)
      if (g.key == d.key) r.fail("grid." + d.key, "is also dispersed in monte_carlo.dispersions");
  if (const YAML::Node n = root["keep"])
    s.keepFull = r.oneOf(n, "keep", {"summary", "full"}) == "full";
  if (const YAML::Node n = root["series_interval_s"]) {
    s.seriesInterval = r.number(n, "series_interval_s");
    if (!(s.seriesInterval > 0)) r.fail("series_interval_s", "value must be > 0 s");
  }
  if (const YAML::Node n = root["slurm"]) parseSlurm(r, n, s);
  return s;
}

StudyFile loadStudy(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw sail::InputError(path + ": cannot open study file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseStudy(ss.str(), path);
}

}  // namespace sail::study
