#include "sail/scenarios/scenario_config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "sail/common/choices.h"
#include "sail/common/errors.h"
#include "sail/common/names.h"
#include "sail/common/yaml_checks.h"
#include "sail/mission/orbit.h"
#include "sail/scenarios/scenario_faults.h"

namespace sail {
namespace {

constexpr double kDeg = kDegToRad;

// The schema: every section and its keys. Order is the order of the docs.
const std::map<std::string, std::vector<std::string>>& schema() {
  static const std::map<std::string, std::vector<std::string>> s{
      {"",
       {"name", "model", "controllers", "gains", "estimator", "control", "allocation", "sensors",
        "sun", "orbit", "steering", "dynamics", "attitude", "simulation", "output", "frames",
        "faults", "vane_actuator", "cm_offset"}},
      {"model", {"file", "sail", "export_modes", "select", "cache_dir", "modes"}},
      {"gains", {"k", "k_prime", "k_v"}},
      {"estimator", {"enabled", "cutoff_hz"}},
      {"control", {"rate_hz"}},
      {"allocation", {"w1", "w2", "slew_rate_limit_deg_s", "lag_time_constant_s"}},
      {"sensors",
       {"attitude_sigma_deg", "attitude_bias_deg", "rate_sigma_deg_s", "rate_bias_deg_s",
        "tip_velocity_sigma_m_s", "tip_velocity_bias_m_s", "hub_velocity_sigma_m_s",
        "hub_velocity_bias_m_s", "seed"}},
      {"sun", {"direction_I", "pressure_Pa"}},
      {"orbit",
       {"mu_m3_s2", "position_m", "velocity_m_s", "a_AU", "e", "i_deg", "raan_deg", "argp_deg",
        "nu_deg"}},
      {"steering", {"law", "cone_deg", "clock_deg", "table", "update_interval_s"}},
      {"dynamics", {"membrane_srp", "paper_linear", "initial_modal_rate"}},
      {"attitude", {"initial_euler_deg", "target_euler_deg", "initial_rate_deg_s"}},
      {"simulation", {"duration_s", "integrator", "accuracy"}},
      {"output", {"interval_s", "states", "plots", "checkpoint_interval_s"}},
      {"frames", {"enabled", "interval_s", "width", "height", "deflection_scale", "camera"}},
      {"vane_actuator",
       {"enabled", "vane_inertia_kg_m2", "motor_inertia_kg_m2", "gear_ratio", "damping_N_m_s_rad",
        "motor_torque_limit_N_m", "bandwidth_hz", "damping_ratio", "steps_per_period"}},
      {"cm_offset", {"b1_m", "b2_m", "billow_m"}},
  };
  return s;
}

std::string joined(const std::vector<std::string>& v) { return joinNames(v); }

// "; did you mean 'section.key'?" for a near miss of a key of \p section.
std::string keyHint(const std::string& section, const std::string& key,
                    const std::vector<std::string>& keys) {
  const auto near = nearMiss(key, keys);
  return near ? "; did you mean '" + (section.empty() ? "" : section + ".") + *near + "'?" : "";
}

// Reports through InputChecker: "<file>: key '<key>' = <value> [<unit>]: <why>".
class Reader : public InputChecker {
 public:
  Reader(const YAML::Node& root, std::string source, std::string baseDir,
         std::set<std::string> overridden = {})
      : InputChecker(std::move(source)),
        root_(root),
        baseDir_(std::move(baseDir)),
        overridden_(std::move(overridden)) {}

  void checkKeys() const {
    if (!root_.IsMap()) throw sail::InputError(source() + ": top level must be a mapping");
    for (const auto& [section, keys] : schema()) {
      const YAML::Node node = section.empty() ? root_ : root_[section];
      if (!section.empty() && node && !node.IsMap())
        fail(section, "must be a mapping with keys " + joined(keys));
      if (!node) continue;
      for (const auto& kv : node) {
        // A complex key ("? a: 1" or "[a, b]: 1") is not a name (found by fuzz/).
        if (!kv.first.IsScalar())
          fail(section.empty() ? "<top level>" : section,
               "keys must be plain names; got a " +
                   std::string(kv.first.IsMap()        ? "mapping"
                               : kv.first.IsSequence() ? "list"
                                                       : "null") +
                   " as a key at line " + std::to_string(kv.first.Mark().line + 1));
        const std::string key = kv.first.as<std::string>();
        if (std::find(keys.begin(), keys.end(), key) != keys.end()) continue;
        const std::string full = section.empty() ? key : section + "." + key;
        fail(full, "unknown key" + keyHint(section, key, keys) + " (valid: " + joined(keys) + ")");
      }
    }
  }

  YAML::Node find(const std::string& dotted) const {
    const auto dot = dotted.find('.');
    if (dot == std::string::npos) return root_[dotted];
    const YAML::Node sec = root_[dotted.substr(0, dot)];
    if (!sec) return YAML::Node(YAML::NodeType::Undefined);
    return sec[dotted.substr(dot + 1)];
  }

  double number(const std::string& key, double def, double lo, double hi, bool loOpen,
                const std::string& unit) const {
    const YAML::Node n = find(key);
    if (!n) return def;
    const Range range{lo, hi, loOpen, false};
    double v;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(key, "'" + scalarText(n) + "'", unit, "not a number; valid range " + range.str());
    }
    checkRange(key, v, range, unit);
    return v;
  }

  int integer(const std::string& key, int def, int lo, int hi) const {
    const YAML::Node n = find(key);
    if (!n) return def;
    int v;
    try {
      v = n.as<int>();
    } catch (const YAML::Exception&) {
      fail(key, "'" + scalarText(n) + "'", "",
           "not an integer; valid range " + Range{double(lo), double(hi)}.str());
    }
    checkRange(key, v, Range{double(lo), double(hi)});
    return v;
  }

  bool boolean(const std::string& key, bool def) const {
    const YAML::Node n = find(key);
    if (!n) return def;
    try {
      return n.as<bool>();
    } catch (const YAML::Exception&) {
      fail(key, "'" + scalarText(n) + "'", "", "not a boolean; valid values true, false");
    }
  }

  std::string text(const std::string& key, const std::string& def) const {
    const YAML::Node n = find(key);
    if (!n) return def;
    if (!n.IsScalar()) fail(key, "must be a string");
    return n.as<std::string>();
  }

  // The enum named by \p key (default \p def), parsed through its one name table.
  template <class E>
  E choice(const std::string& key, E def, const ChoiceTable<E>& table) const {
    const YAML::Node n = find(key);
    if (!n) return def;
    return table.parse(text(key, ""), source() + ": key '" + key + "'");
  }

  Eigen::Vector3d vec3(const std::string& key, const Eigen::Vector3d& def, double lo, double hi,
                       const std::string& unit) const {
    const YAML::Node n = find(key);
    if (!n) return def;
    if (!n.IsSequence() || n.size() != 3) fail(key, "must be a list of 3 numbers [" + unit + "]");
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) {
      try {
        v[i] = n[i].as<double>();
      } catch (const YAML::Exception&) {
        fail(key, "element " + std::to_string(i) + " ('" + scalarText(n[i]) + "') is not a number");
      }
      checkRange(key + "[" + std::to_string(i) + "]", v[i], Range{lo, hi}, unit);
    }
    return v;
  }

  // A path value: one given in the text is relative to baseDir (the scenario file's folder),
  // one given as an override (--set, Python) to the working directory.
  std::string path(const std::string& key) const {
    const std::string p = text(key, "");
    if (p.empty()) return p;
    const std::filesystem::path fp(p);
    if (fp.is_absolute() || overridden_.count(key)) return fp.lexically_normal().string();
    return (std::filesystem::path(baseDir_) / fp).lexically_normal().string();
  }

  // "key 'model.sail' = 'x.yaml' (in <source>, relative to its folder <dir>)", for messages
  // about the file the key names.
  std::string origin(const std::string& key) const {
    const std::string given = text(key, "");
    const std::string where =
        std::filesystem::path(given).is_absolute() ? "an absolute path"
        : overridden_.count(key)
            ? "given as an override (--set), relative to the working directory " +
                  std::filesystem::current_path().string()
            : "in " + source() + ", relative to its folder " +
                  std::filesystem::absolute(baseDir_).lexically_normal().string();
    return "key '" + key + "' = '" + given + "' (" + where + ")";
  }

  static std::string scalarText(const YAML::Node& n) {
    if (n.IsScalar()) return n.Scalar();
    YAML::Emitter e;
    e << YAML::Flow << n;
    return e.c_str();
  }

  const YAML::Node& root() const { return root_; }

 private:
  YAML::Node root_;
  std::string baseDir_;
  std::set<std::string> overridden_;  // keys set by an override
};

// Refuses a scenario whose duration / interval implies more than \p limit samples.
void checkWorkBound(const Reader& r, const std::string& key, double duration, double interval,
                    double limit, const std::string& what) {
  const double n = std::floor(duration / interval) + 1;
  if (n <= limit) return;
  std::ostringstream m;
  m << "simulation.duration_s / " << key << " = " << duration << " s / " << interval
    << " s would produce " << n << " " << what << ", more than the limit of " << limit
    << " (docs/scenarios.md); use a larger interval or a shorter duration";
  r.fail(key, m.str());
}

// Applies one override; false when it removed its key.
bool applyOverride(YAML::Node root, const Override& ov, const std::string& source) {
  const auto& [key, value] = ov;
  YAML::Node parsed;
  try {
    parsed = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    throw sail::InputError(source + ": --set " + key + "=" + value + ": value is not valid YAML (" +
                           e.what() + ")");
  }
  const auto dot = key.find('.');
  const std::string section = dot == std::string::npos ? "" : key.substr(0, dot);
  const std::string leaf = dot == std::string::npos ? key : key.substr(dot + 1);
  const auto& sch = schema();
  if (!section.empty() && !sch.count(section))
    throw sail::InputError(source + ": --set " + key + ": unknown section '" + section + "'" +
                           didYouMean(section, sch.at("")));
  const auto& keys = sch.at(section);
  if (std::find(keys.begin(), keys.end(), leaf) == keys.end())
    throw sail::InputError(source + ": --set " + key + ": unknown key" +
                           keyHint(section, leaf, keys) + " (valid: " + joined(keys) + ")");
  YAML::Node parent = section.empty() ? root : root[section];
  const bool modelPath = section == "model" && (leaf == "file" || leaf == "sail");
  // --set key=null (or key=) removes the key; so does '' for the model's file or sail (the
  // spelling that worked before null did).
  if (parsed.IsNull() || (modelPath && parsed.IsScalar() && parsed.Scalar().empty())) {
    if (parent.IsMap()) parent.remove(leaf);
    return false;
  }
  // The model is one file or one sail description: giving one replaces the other.
  if (modelPath && parent.IsMap()) parent.remove(leaf == "file" ? "sail" : "file");
  parent[leaf] = parsed;
  return true;
}

}  // namespace

namespace {
// `rk4` was the name of Simbody's Runge-Kutta-Feldberg integrator (not a classical RK4); the
// spelling is accepted for one release. \p where: "file: key 'simulation.integrator': " or "".
void warnDeprecatedRk4(const std::string& where) {
  std::cerr << "warning: " << where
            << "integrator 'rk4' is deprecated: it is Simbody's Runge-Kutta-Feldberg integrator, "
               "now called 'rk_feldberg'; 'rk4' will be removed in the next release\n";
}

}  // namespace

const ChoiceTable<IntegratorType>& integratorTypes() {
  static const ChoiceTable<IntegratorType> t{{IntegratorType::RkMerson, "rk_merson"},
                                             {IntegratorType::Rk3, "rk3"},
                                             {IntegratorType::RkFeldberg, "rk_feldberg"},
                                             {IntegratorType::Cpodes, "cpodes"},
                                             {IntegratorType::Verlet, "verlet"}};
  return t;
}

const std::string& toString(IntegratorType type) { return integratorTypes().name(type); }

const std::vector<std::string>& integratorNames() { return integratorTypes().names(); }

IntegratorType parseIntegratorType(const std::string& name) {
  if (name == "rk4") {
    warnDeprecatedRk4("");
    return IntegratorType::RkFeldberg;
  }
  return integratorTypes().parse(name, "integrator");
}

const ChoiceTable<SteeringLawType>& steeringLawTypes() {
  static const ChoiceTable<SteeringLawType> t{{SteeringLawType::Fixed, "fixed"},
                                              {SteeringLawType::LocallyOptimal, "locally_optimal"},
                                              {SteeringLawType::Table, "table"}};
  return t;
}

const ExportSelections& exportSelections() {
  static const ExportSelections t{{ExportSelection::Count, "count"},
                                  {ExportSelection::Participation, "participation"}};
  return t;
}

IntegratorType runIntegrator(const ScenarioConfig& config, bool controlled) {
  if (config.integrator) return *config.integrator;
  return controlled && config.controlRateHz >= kRk3MinControlRateHz ? IntegratorType::Rk3
                                                                    : IntegratorType::RkMerson;
}

std::string integratorSetting(const ScenarioConfig& config) {
  return config.integrator ? toString(*config.integrator) : "default";
}

std::string toString(const RunController& controller) {
  return controller ? toString(*controller) : "none";
}

const std::vector<std::string>& runControllerNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& e : controllerTypeNames()) v.push_back(e.second);
    v.push_back("none");
    return v;
  }();
  return names;
}

RunController parseRunController(const std::string& name) {
  if (name == "none") return std::nullopt;
  for (const auto& [t, n] : controllerTypeNames())
    if (n == name) return t;
  throw sail::InputError("controller " + notOneOf(name, runControllerNames()));
}

Override parseOverride(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw sail::InputError("--set '" + text + "': expected key=value (e.g. gains.k=4)");
  return {text.substr(0, eq), text.substr(eq + 1)};
}

namespace {

// model.*: the model file or the sail description, and the modes.
void readModel(const Reader& r, ScenarioConfig& c) {
  c.modelFile = r.path("model.file");
  c.sailFile = r.path("model.sail");
  if (c.modelFile.empty() == c.sailFile.empty())
    r.fail("model", std::string(c.modelFile.empty() ? "neither is given: " : "both are given: ") +
                        "give exactly one of model.file (a modal model .h5) or model.sail (a sail "
                        "description exported on demand); --set model.file=X replaces the file's "
                        "model.sail (and the reverse), --set model.sail=null removes it");
  c.modelOrigin = r.origin(c.modelFile.empty() ? "model.sail" : "model.file");
  c.exportModes = r.integer("model.export_modes", c.exportModes, 1, 2000);
  c.exportSelect = r.choice("model.select", c.exportSelect, exportSelections());
  if (r.find("model.cache_dir")) c.cacheDir = r.path("model.cache_dir");
  c.modes = r.integer("model.modes", std::min(c.modes, c.exportModes), 0, 2000);
  if (!c.sailFile.empty() && c.modes > c.exportModes)
    r.fail("model.modes", "value " + std::to_string(c.modes) +
                              " exceeds model.export_modes = " + std::to_string(c.exportModes));
}

// controllers: a name or a list of distinct names.
void readControllers(const Reader& r, const YAML::Node& n, ScenarioConfig& c) {
  std::vector<std::string> list;
  const std::vector<std::string>& valid = runControllerNames();
  if (n.IsScalar())
    list.push_back(n.as<std::string>());
  else if (n.IsSequence())
    for (const auto& x : n) list.push_back(Reader::scalarText(x));
  else
    r.fail("controllers", "must be a name or a list of names (" + joined(valid) + ")");
  if (list.empty()) r.fail("controllers", "the list is empty; give at least one controller");
  for (const auto& x : list)
    if (std::find(valid.begin(), valid.end(), x) == valid.end())
      r.fail("controllers", notOneOf(x, valid));
  for (size_t i = 0; i < list.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (list[i] == list[j])
        r.fail("controllers", "'" + list[i] +
                                  "' is listed twice; each controller runs once "
                                  "(into <out>/" +
                                  list[i] + ")");
  c.controllers.clear();
  for (const auto& x : list) c.controllers.push_back(parseRunController(x));
}

// gains.*, estimator.*, control.*, allocation.*.
void readControl(const Reader& r, ScenarioConfig& c) {
  c.k = r.number("gains.k", c.k, 0, 1e9, true, "N m");
  c.kPrime = r.number("gains.k_prime", c.kPrime, 0, 1e12, false, "N m s/rad");
  if (const YAML::Node n = r.find("gains.k_v"); n && !(n.IsScalar() && n.Scalar() == "auto"))
    c.kV = r.number("gains.k_v", c.kV, 0, 1e12, false, "N s/m");
  c.estimator = r.boolean("estimator.enabled", c.estimator);
  c.estimatorCutoffHz = r.number("estimator.cutoff_hz", c.estimatorCutoffHz, 0, 1e3, true, "Hz");
  c.controlRateHz = r.number("control.rate_hz", c.controlRateHz, 0, 1e4, true, "Hz");
  c.w1 = r.number("allocation.w1", c.w1, 0, 1, false, "");
  c.w2 = r.number("allocation.w2", c.w2, 0, 1, false, "");
  if (c.w1 + c.w2 <= 0) r.fail("allocation.w1", "w1 + w2 must be > 0");
  c.slewRateLimit =
      r.number("allocation.slew_rate_limit_deg_s", 0.0, 0, 1e6, false, "deg/s") * kDeg;
  c.lagTimeConstant = r.number("allocation.lag_time_constant_s", 0.0, 0, 1e6, false, "s");
}

// sensors.*: noise and bias of each measurement, and the seed.
void readSensors(const Reader& r, ScenarioConfig& c) {
  c.sensors.attitudeSigma =
      r.number("sensors.attitude_sigma_deg", 0.0, 0, 180, false, "deg") * kDeg;
  c.sensors.attitudeBias =
      r.number("sensors.attitude_bias_deg", 0.0, -180, 180, false, "deg") * kDeg;
  c.sensors.rateSigma = r.number("sensors.rate_sigma_deg_s", 0.0, 0, 1e3, false, "deg/s") * kDeg;
  c.sensors.rateBias = r.number("sensors.rate_bias_deg_s", 0.0, -1e3, 1e3, false, "deg/s") * kDeg;
  c.sensors.tipVelocitySigma =
      r.number("sensors.tip_velocity_sigma_m_s", 0.0, 0, 1e3, false, "m/s");
  c.sensors.tipVelocityBias =
      r.number("sensors.tip_velocity_bias_m_s", 0.0, -1e3, 1e3, false, "m/s");
  c.sensors.hubVelocitySigma =
      r.number("sensors.hub_velocity_sigma_m_s", 0.0, 0, 1e3, false, "m/s");
  c.sensors.hubVelocityBias =
      r.number("sensors.hub_velocity_bias_m_s", 0.0, -1e3, 1e3, false, "m/s");
  if (const YAML::Node n = r.find("sensors.seed")) {
    try {
      c.sensors.seed = n.as<std::uint64_t>();
    } catch (const YAML::Exception&) {
      r.fail("sensors.seed", "'" + Reader::scalarText(n) + "'", "",
             "not an integer; valid range [0, 18446744073709551615]");
    }
  }
}

// sun.*, dynamics.* and attitude.*.
void readSunDynamicsAttitude(const Reader& r, ScenarioConfig& c) {
  c.sunDirection_I = r.vec3("sun.direction_I", c.sunDirection_I, -1e9, 1e9, "");
  if (c.sunDirection_I.norm() < 1e-12) r.fail("sun.direction_I", "must not be the zero vector");
  c.sunDirection_I.normalize();
  c.pressure = r.number("sun.pressure_Pa", c.pressure, 0, 1.0, false, "Pa");
  c.membraneSrp = r.boolean("dynamics.membrane_srp", c.membraneSrp);
  c.paperLinear = r.boolean("dynamics.paper_linear", c.paperLinear);
  c.initialModalRate =
      r.number("dynamics.initial_modal_rate", c.initialModalRate, -1e3, 1e3, false, "kg^1/2 m/s");

  c.initialEuler =
      r.vec3("attitude.initial_euler_deg", c.initialEuler / kDeg, -360, 360, "deg") * kDeg;
  c.targetEuler =
      r.vec3("attitude.target_euler_deg", c.targetEuler / kDeg, -360, 360, "deg") * kDeg;
  c.initialRate_B =
      r.vec3("attitude.initial_rate_deg_s", c.initialRate_B / kDeg, -1e3, 1e3, "deg/s") * kDeg;
}

// orbit.*: the initial heliocentric state, from position and velocity or from elements.
void readOrbit(const Reader& r, ScenarioConfig& c) {
  if (!r.root()["orbit"]) return;
  OrbitConfig& o = c.orbit;
  o.enabled = true;
  if (r.find("sun.direction_I"))
    r.fail("sun.direction_I",
           "cannot be given with an orbit section: the Sun sits at the origin of I and its "
           "direction follows from the sail's position");
  o.mu = r.number("orbit.mu_m3_s2", o.mu, 0, 1e30, true, "m^3/s^2");
  const bool cartesian = r.find("orbit.position_m") || r.find("orbit.velocity_m_s") ? true : false;
  const bool elements = r.find("orbit.a_AU") ? true : false;
  if (cartesian == elements)
    r.fail("orbit",
           "give either orbit.position_m and orbit.velocity_m_s, or the elements "
           "orbit.a_AU (with e, i_deg, raan_deg, argp_deg, nu_deg, default 0)");
  if (cartesian) {
    if (!r.find("orbit.position_m") || !r.find("orbit.velocity_m_s"))
      r.fail(r.find("orbit.position_m") ? "orbit.velocity_m_s" : "orbit.position_m",
             "missing: give both orbit.position_m and orbit.velocity_m_s");
    o.r_I = r.vec3("orbit.position_m", o.r_I, -1e14, 1e14, "m");
    o.v_I = r.vec3("orbit.velocity_m_s", o.v_I, -1e6, 1e6, "m/s");
    if (!(o.r_I.norm() > 1e6))
      r.fail("orbit.position_m", "the distance from the Sun |r| = " + formatNumber(o.r_I.norm()) +
                                     " m must be > 1e6 m (the Sun is at the origin)");
    return;
  }
  for (const char* k : {"orbit.position_m", "orbit.velocity_m_s"})
    if (r.find(k)) r.fail(k, "cannot be combined with the elements (orbit.a_AU)");
  mission::OrbitElements el;
  el.a = r.number("orbit.a_AU", 1.0, 1e-3, 1e3, false, "AU") * mission::kAu;
  el.e = r.number("orbit.e", 0.0, 0, 1, false, "");
  if (el.e >= 1.0) r.fail("orbit.e", "value 1 is not a closed orbit; valid range [0, 1)");
  el.i = r.number("orbit.i_deg", 0.0, 0, 180, false, "deg") * kDeg;
  el.raan = r.number("orbit.raan_deg", 0.0, -360, 360, false, "deg") * kDeg;
  el.argp = r.number("orbit.argp_deg", 0.0, -360, 360, false, "deg") * kDeg;
  el.nu = r.number("orbit.nu_deg", 0.0, -360, 360, false, "deg") * kDeg;
  const mission::CartesianState s = mission::stateFromElements(el, o.mu);
  o.r_I = s.r;
  o.v_I = s.v;
}

// steering.table: CSV with a header naming time_s and cone_deg (clock_deg optional, default
// 90: in the orbit plane, positive cone towards the direction of motion); time increasing.
void readSteeringTable(const Reader& r, SteeringConfig& st) {
  std::ifstream in(st.table);
  if (!in) r.fail("steering.table", "'" + st.table + "'", "", "cannot open the file");
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream hs(line);
  for (std::string n; std::getline(hs, n, ',');) names.push_back(n);
  auto column = [&](const std::string& n) {
    return int(std::find(names.begin(), names.end(), n) - names.begin());
  };
  const int it = column("time_s"), ic = column("cone_deg"), ik = column("clock_deg");
  const int n = int(names.size());
  if (it == n || ic == n)
    r.fail("steering.table", "'" + st.table + "'", "",
           "the header must name the columns time_s and cone_deg (found: " + line + ")");
  for (int row = 2; std::getline(in, line); ++row) {
    if (line.empty()) continue;
    std::vector<double> v;
    std::stringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) v.push_back(std::strtod(x.c_str(), nullptr));
    const std::string where = st.table + " line " + std::to_string(row);
    if (int(v.size()) != n)
      r.fail("steering.table", where + ": " + std::to_string(v.size()) + " values for " +
                                   std::to_string(n) + " columns");
    if (!st.tableTime.empty() && !(v[it] > st.tableTime.back()))
      r.fail("steering.table", where + ": time_s = " + formatNumber(v[it]) +
                                   " must increase (previous " + formatNumber(st.tableTime.back()) +
                                   ")");
    if (!(std::abs(v[ic]) <= 90))
      r.fail("steering.table", where + ": cone_deg = " + formatNumber(v[ic]) +
                                   " is outside the valid range [-90, 90] deg");
    st.tableTime.push_back(v[it]);
    st.tableCone.push_back(v[ic] * kDeg);
    st.tableClock.push_back((ik < n ? v[ik] : 90.0) * kDeg);
  }
  if (st.tableTime.size() < 2)
    r.fail("steering.table", "'" + st.table + "'", "", "needs at least 2 rows");
}

// steering.*: the attitude command on the orbit.
void readSteering(const Reader& r, ScenarioConfig& c) {
  if (!r.root()["steering"]) return;
  SteeringConfig& st = c.steering;
  st.enabled = true;
  if (!c.orbit.enabled)
    r.fail("steering",
           "needs an orbit section (the command is relative to "
           "the Sun line and the orbit)");
  if (r.find("attitude.target_euler_deg"))
    r.fail("attitude.target_euler_deg",
           "cannot be combined with steering: the steering law "
           "gives the target attitude");
  st.law = r.choice("steering.law", st.law, steeringLawTypes());
  st.startOnCommand = r.find("attitude.initial_euler_deg") ? false : true;
  st.cone = r.number("steering.cone_deg", 0.0, -90, 90, false, "deg") * kDeg;
  st.clock = r.number("steering.clock_deg", 0.0, -360, 360, false, "deg") * kDeg;
  st.updateInterval = r.number("steering.update_interval_s", st.updateInterval, 0, 1e8, true, "s");
  st.table = r.path("steering.table");
  if ((st.law == SteeringLawType::Table) != !st.table.empty())
    r.fail("steering.table", st.law == SteeringLawType::Table
                                 ? "missing: steering.law table needs steering.table (a CSV file)"
                                 : "is only read by steering.law: table");
  if (st.law == SteeringLawType::Table) readSteeringTable(r, st);
}

// simulation.* and output.*.
void readSimulationOutput(const Reader& r, ScenarioConfig& c) {
  c.duration = r.number("simulation.duration_s", c.duration, 0, 1e8, true, "s");
  if (r.find("simulation.integrator")) {  // absent: the run's default (runIntegrator)
    const std::string v = r.text("simulation.integrator", "");
    if (v == "rk4") {
      warnDeprecatedRk4(r.source() + ": key 'simulation.integrator': ");
      c.integrator = IntegratorType::RkFeldberg;
    } else {
      c.integrator = r.choice("simulation.integrator", IntegratorType::RkMerson, integratorTypes());
    }
  }
  c.accuracy = r.number("simulation.accuracy", c.accuracy, 0, 0.1, true, "");

  c.outputInterval = r.number("output.interval_s", c.outputInterval, 0, 1e6, true, "s");
  c.writeStates = r.boolean("output.states", c.writeStates);
  c.plots = r.boolean("output.plots", c.plots);

  checkWorkBound(r, "output.interval_s", c.duration, c.outputInterval, kMaxOutputRows,
                 "output rows");
  if (const YAML::Node n = r.find("output.checkpoint_interval_s")) {
    // 0 (or absent) = off; otherwise at least 1 s: each checkpoint rewrites the samples so far.
    const double v = r.number("output.checkpoint_interval_s", 0.0, 0, 1e8, false, "s");
    if (v != 0.0 && v < 1.0) {
      std::ostringstream m;
      m << "value " << v << " s is outside the valid range: 0 (off) or [1, 1e+08] s";
      r.fail("output.checkpoint_interval_s", m.str());
    }
    c.checkpointInterval = v;
  }
}

// frames.*: frames rendered during the run.
void readFrames(const Reader& r, ScenarioConfig& c) {
  c.frames = r.boolean("frames.enabled", c.frames);
  c.frameInterval = r.number("frames.interval_s", c.frameInterval, 0, 1e8, true, "s");
  c.frameWidth = r.integer("frames.width", c.frameWidth, 16, 8192);
  c.frameHeight = r.integer("frames.height", c.frameHeight, 16, 8192);
  c.deflectionScale = r.number("frames.deflection_scale", c.deflectionScale, 0, 1e9, false, "");
  c.camera = r.choice("frames.camera", c.camera, cameraModes());
  if (c.frames)
    checkWorkBound(r, "frames.interval_s", c.duration, c.frameInterval, kMaxFrames, "frames");
  if (c.frames && c.checkpointInterval > 0)
    r.fail("frames.enabled",
           "value true cannot be combined with output.checkpoint_interval_s = " +
               formatNumber(c.checkpointInterval) +
               " s (frames rendered during a run are not resumable); render the "
               "run afterwards with sail_render --run, or set frames.enabled: false");
}

// vane_actuator.*: the second-order vane actuator (vane_actuation.h), off by default.
void readActuator(const Reader& r, ScenarioConfig& c) {
  VaneActuatorOptions& a = c.actuator;
  a.enabled = r.boolean("vane_actuator.enabled", a.enabled);
  a.vaneInertia =
      r.number("vane_actuator.vane_inertia_kg_m2", a.vaneInertia, 0, 1e9, true, "kg m^2");
  a.motorInertia =
      r.number("vane_actuator.motor_inertia_kg_m2", a.motorInertia, 0, 1e9, false, "kg m^2");
  a.gearRatio = r.number("vane_actuator.gear_ratio", a.gearRatio, 0, 1e7, true, "");
  a.damping = r.number("vane_actuator.damping_N_m_s_rad", a.damping, 0, 1e9, false, "N m s/rad");
  a.motorTorqueLimit =
      r.number("vane_actuator.motor_torque_limit_N_m", a.motorTorqueLimit, 0, 1e9, true, "N m");
  a.bandwidthHz = r.number("vane_actuator.bandwidth_hz", a.bandwidthHz, 0, 1e3, true, "Hz");
  a.dampingRatio = r.number("vane_actuator.damping_ratio", a.dampingRatio, 0, 100, false, "");
  a.stepsPerPeriod =
      r.number("vane_actuator.steps_per_period", a.stepsPerPeriod, 4, 1e6, false, "");
}

// cm_offset.*: the centre-of-mass / centre-of-pressure offset (scalars, so that a study can
// disperse each).
void readCmOffset(const Reader& r, ScenarioConfig& c) {
  CmOffset& o = c.cmOffset;
  o.inPlane_B[0] = r.number("cm_offset.b1_m", o.inPlane_B[0], -100, 100, false, "m");
  o.inPlane_B[1] = r.number("cm_offset.b2_m", o.inPlane_B[1], -100, 100, false, "m");
  o.billow = r.number("cm_offset.billow_m", o.billow, -100, 100, false, "m");
}

}  // namespace

ScenarioConfig parseScenario(const std::string& yamlText, const std::string& sourceName,
                             const std::string& baseDir, const std::vector<Override>& overrides) {
  YAML::Node root;
  try {
    root = YAML::Load(yamlText);
  } catch (const YAML::Exception& e) {
    throw sail::InputError(sourceName + ": not valid YAML: " + e.what());
  }
  checkYamlDuplicateKeys(yamlText, sourceName);  // yaml-cpp keeps the first silently
  if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) throw sail::InputError(sourceName + ": top level must be a mapping");
  std::set<std::string> overridden;
  for (const auto& ov : overrides) {
    if (!applyOverride(root, ov, sourceName)) continue;
    overridden.insert(ov.first);
    if (ov.first == "model.file" || ov.first == "model.sail")
      overridden.erase(ov.first == "model.file" ? "model.sail" : "model.file");
  }

  const Reader r(root, sourceName, baseDir, overridden);
  r.checkKeys();
  ScenarioConfig c;
  c.sourceFile = sourceName;
  c.name = r.text("name", c.name);
  if (const std::string why = folderNameProblem(c.name); !why.empty())
    r.fail("name", "'" + oneLine(c.name) + "'", "",
           std::string("must be ") + kFolderNameRules + ": " + why);

  readModel(r, c);
  if (const YAML::Node n = root["controllers"]) readControllers(r, n, c);
  readControl(r, c);
  readSensors(r, c);
  readSunDynamicsAttitude(r, c);
  readOrbit(r, c);
  readSteering(r, c);
  readSimulationOutput(r, c);
  readFrames(r, c);
  c.faults = parseFaults(root["faults"], sourceName, c.duration);  // scenario_faults.cpp
  readActuator(r, c);
  readCmOffset(r, c);
  return c;
}

ScenarioConfig loadScenario(const std::string& path, const std::vector<Override>& overrides) {
  std::ifstream in(path);
  if (!in) throw sail::InputError(path + ": cannot open scenario file");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string dir = std::filesystem::path(path).parent_path().string();
  return parseScenario(ss.str(), path, dir.empty() ? "." : dir, overrides);
}

}  // namespace sail
