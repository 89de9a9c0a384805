#include "sail/scenarios/checkpoint.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "sail/common/checksum.h"
#include "sail/common/errors.h"
#include "sail/scenarios/run_output.h"

namespace sail {
namespace {

using json = nlohmann::json;

// ---- exact doubles --------------------------------------------------------------------

std::string hex(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", v);  // exact; "nan", "inf", "-inf" for the others
  return buf;
}

json hexArray(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(hex(x));
  return a;
}

// Reads a document while naming the file and the key of anything wrong in it.
class Reader : public InputChecker {
 public:
  explicit Reader(std::string source) : InputChecker(std::move(source)) {}
  const json& at(const json& j, const std::string& parent, const std::string& key) const {
    const std::string full = parent.empty() ? key : parent + "." + key;
    if (!j.is_object() || !j.contains(key)) fail(full, "missing");
    return j.at(key);
  }
  double real(const json& j, const std::string& key) const {
    if (!j.is_string()) fail(key, "expected a hexadecimal float string, got " + j.dump());
    const std::string s = j.get<std::string>();
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || *end != '\0') fail(key, "value '" + s + "' is not a number");
    return v;
  }
  std::vector<double> reals(const json& j, const std::string& key) const {
    if (!j.is_array()) fail(key, "expected a list of hexadecimal float strings");
    std::vector<double> v;
    v.reserve(j.size());
    for (size_t i = 0; i < j.size(); ++i)
      v.push_back(real(j[i], key + "[" + std::to_string(i) + "]"));
    return v;
  }
  long integer(const json& j, const std::string& key) const {
    if (!j.is_number_integer()) fail(key, "expected an integer, got " + j.dump());
    return j.get<long>();
  }
  std::string text(const json& j, const std::string& key) const {
    if (!j.is_string()) fail(key, "expected a string, got " + j.dump());
    return j.get<std::string>();
  }
};

// ---- discrete variables ---------------------------------------------------------------

// Stores the value of \p v if its type is one a checkpoint knows; false otherwise.
bool storeValue(const SimTK::AbstractValue& v, SavedDiscreteVariable& out) {
  if (SimTK::Value<SimTK::Vec8>::isA(v)) {
    const SimTK::Vec8& x = SimTK::Value<SimTK::Vec8>::downcast(v).get();
    out.type = "Vec8";
    out.values.assign(&x[0], &x[0] + 8);
  } else if (SimTK::Value<SimTK::Vector>::isA(v)) {
    const SimTK::Vector& x = SimTK::Value<SimTK::Vector>::downcast(v).get();
    out.type = "Vector";
    for (int i = 0; i < x.size(); ++i) out.values.push_back(x[i]);
  } else if (SimTK::Value<SimTK::Vec3>::isA(v)) {
    const SimTK::Vec3& x = SimTK::Value<SimTK::Vec3>::downcast(v).get();
    out.type = "Vec3";
    out.values.assign(&x[0], &x[0] + 3);
  } else if (SimTK::Value<SimTK::Real>::isA(v)) {
    out.type = "Real";
    out.values = {SimTK::Value<SimTK::Real>::downcast(v).get()};
  } else if (SimTK::Value<int>::isA(v)) {
    out.type = "int";
    out.values = {static_cast<double>(SimTK::Value<int>::downcast(v).get())};
  } else if (SimTK::Value<bool>::isA(v)) {
    out.type = "bool";
    out.values = {SimTK::Value<bool>::downcast(v).get() ? 1.0 : 0.0};
  } else {
    return false;
  }
  return true;
}

void loadValue(const SavedDiscreteVariable& d, SimTK::AbstractValue& v, const std::string& where,
               const std::string& source) {
  auto sizeCheck = [&](size_t n) {
    if (d.values.size() != n)
      throw sail::InputError(source + ": discrete variable " + where + " (" + d.type + ") has " +
                             std::to_string(d.values.size()) + " values, the model's has " +
                             std::to_string(n));
  };
  auto typeFail = [&]() {
    throw sail::InputError(source + ": discrete variable " + where + " is a " + d.type +
                           " in the checkpoint but a " + v.getTypeName() + " in the model");
  };
  if (d.type == "Vec8") {
    if (!SimTK::Value<SimTK::Vec8>::isA(v)) typeFail();
    sizeCheck(8);
    SimTK::Vec8& x = SimTK::Value<SimTK::Vec8>::updDowncast(v).upd();
    for (int i = 0; i < 8; ++i) x[i] = d.values[static_cast<size_t>(i)];
  } else if (d.type == "Vector") {
    if (!SimTK::Value<SimTK::Vector>::isA(v)) typeFail();
    SimTK::Vector& x = SimTK::Value<SimTK::Vector>::updDowncast(v).upd();
    sizeCheck(static_cast<size_t>(x.size()));
    for (int i = 0; i < x.size(); ++i) x[i] = d.values[static_cast<size_t>(i)];
  } else if (d.type == "Vec3") {
    if (!SimTK::Value<SimTK::Vec3>::isA(v)) typeFail();
    sizeCheck(3);
    SimTK::Vec3& x = SimTK::Value<SimTK::Vec3>::updDowncast(v).upd();
    for (int i = 0; i < 3; ++i) x[i] = d.values[static_cast<size_t>(i)];
  } else if (d.type == "Real") {
    if (!SimTK::Value<SimTK::Real>::isA(v)) typeFail();
    sizeCheck(1);
    SimTK::Value<SimTK::Real>::updDowncast(v).upd() = d.values[0];
  } else if (d.type == "int") {
    if (!SimTK::Value<int>::isA(v)) typeFail();
    sizeCheck(1);
    SimTK::Value<int>::updDowncast(v).upd() = static_cast<int>(d.values[0]);
  } else if (d.type == "bool") {
    if (!SimTK::Value<bool>::isA(v)) typeFail();
    sizeCheck(1);
    SimTK::Value<bool>::updDowncast(v).upd() = d.values[0] != 0.0;
  } else {
    throw sail::InputError(source + ": discrete variable " + where + ": unknown type '" + d.type +
                           "'");
  }
}

std::string place(int sub, int ix) {
  return "(subsystem " + std::to_string(sub) + ", index " + std::to_string(ix) + ")";
}

std::vector<double> toStd(const SimTK::Vector& v) {
  std::vector<double> out(static_cast<size_t>(v.size()));
  for (int i = 0; i < v.size(); ++i) out[static_cast<size_t>(i)] = v[i];
  return out;
}

void fromStd(const std::vector<double>& in, SimTK::Vector& v, const std::string& what,
             const std::string& source) {
  if (static_cast<int>(in.size()) != v.size())
    throw sail::InputError(source + ": " + what + " has " + std::to_string(in.size()) +
                           " entries, the model's State has " + std::to_string(v.size()));
  for (int i = 0; i < v.size(); ++i) v[i] = in[static_cast<size_t>(i)];
}

}  // namespace

SavedState saveState(const SimTK::State& s) {
  SavedState out;
  out.time = s.getTime();
  out.q = toStd(s.getQ());
  out.u = toStd(s.getU());
  out.z = toStd(s.getZ());
  for (int sub = 0; sub < s.getNumSubsystems(); ++sub) {
    const SimTK::SubsystemIndex si(sub);
    for (int ix = 0;; ++ix) {
      const SimTK::DiscreteVariableIndex di(ix);
      if (!s.hasDiscreteVar(SimTK::DiscreteVarKey(si, di))) break;
      const SimTK::AbstractValue& v = s.getDiscreteVariable(si, di);
      // Configuration, not run state: Model/Instance-stage variables, and the matter
      // subsystem's own per-stage variables (SBTimeVars ... SBAccelerationVars: prescribed
      // motion and constraint settings, which the sail's System does not use), rebuilt
      // identically from the same scenario and model.
      const std::string type = v.getTypeName();
      if (s.getDiscreteVarInvalidatesStage(si, di) <= SimTK::Stage::Instance ||
          type.rfind("SB", 0) == 0) {
        out.configuration.push_back(std::to_string(sub) + ":" + std::to_string(ix) + ":" +
                                    std::string(v.getTypeName()));
        continue;
      }
      SavedDiscreteVariable d;
      d.subsystem = sub;
      d.index = ix;
      if (!storeValue(v, d))
        throw std::logic_error("checkpoint: discrete variable " + place(sub, ix) + " of type " +
                               std::string(v.getTypeName()) +
                               " cannot be stored (teach sail/scenarios/checkpoint.h its type)");
      out.discrete.push_back(std::move(d));
    }
  }
  return out;
}

void updateSavedState(const SimTK::State& s, SavedState& saved) {
  saved.time = s.getTime();
  auto copy = [](const SimTK::Vector& v, std::vector<double>& out) {
    out.resize(static_cast<size_t>(v.size()));
    for (int i = 0; i < v.size(); ++i) out[static_cast<size_t>(i)] = v[i];
  };
  copy(s.getQ(), saved.q);
  copy(s.getU(), saved.u);
  copy(s.getZ(), saved.z);
  for (SavedDiscreteVariable& d : saved.discrete) {
    d.values.clear();
    const std::string type = d.type;
    if (!storeValue(s.getDiscreteVariable(SimTK::SubsystemIndex(d.subsystem),
                                          SimTK::DiscreteVariableIndex(d.index)),
                    d) ||
        d.type != type)
      throw std::logic_error("checkpoint: discrete variable " + place(d.subsystem, d.index) +
                             " changed its type");
  }
}

void restoreState(const SavedState& saved, SimTK::State& s, const std::string& source) {
  const SavedState layout = saveState(s);  // the places and types of this System's State
  if (layout.configuration != saved.configuration)
    throw sail::InputError(source +
                           ": the State's configuration variables differ from "
                           "the model's (another Simbody or another system layout)");
  if (layout.discrete.size() != saved.discrete.size())
    throw sail::InputError(source + ": " + std::to_string(saved.discrete.size()) +
                           " discrete variables, the model's State has " +
                           std::to_string(layout.discrete.size()));
  s.setTime(saved.time);
  fromStd(saved.q, s.updQ(), "q", source);
  fromStd(saved.u, s.updU(), "u", source);
  fromStd(saved.z, s.updZ(), "z", source);
  for (size_t k = 0; k < saved.discrete.size(); ++k) {
    const SavedDiscreteVariable& d = saved.discrete[k];
    if (d.subsystem != layout.discrete[k].subsystem || d.index != layout.discrete[k].index)
      throw sail::InputError(source + ": discrete variable " + place(d.subsystem, d.index) +
                             " is not where the model's State has one");
    const SimTK::SubsystemIndex si(d.subsystem);
    const SimTK::DiscreteVariableIndex di(d.index);
    loadValue(d, s.updDiscreteVariable(si, di), place(d.subsystem, d.index), source);
  }
}

std::string scenarioChecksum(const ScenarioConfig& c) {
  // Every field a run's trajectory or outputs depend on, exactly (hex floats). Not included:
  // sourceFile, modelFile, sailFile, cacheDir (paths: the model's own checksum is compared),
  // controllers (the checkpoint names its run), plots (figures are drawn at the end).
  std::ostringstream t;
  auto v3 = [&](const Eigen::Vector3d& v) { return hex(v[0]) + "," + hex(v[1]) + "," + hex(v[2]); };
  t << "name=" << c.name << "\nexport_modes=" << c.exportModes
    << "\nselect=" << exportSelections().name(c.exportSelect) << "\nmodes=" << c.modes
    << "\nk=" << hex(c.k) << "\nk_prime=" << hex(c.kPrime) << "\nk_v=" << hex(c.kV)
    << "\nestimator=" << c.estimator << "\ncutoff=" << hex(c.estimatorCutoffHz)
    << "\nrate=" << hex(c.controlRateHz) << "\nnoise=" << hex(c.sensors.attitudeSigma) << ","
    << hex(c.sensors.attitudeBias) << "," << hex(c.sensors.rateSigma) << ","
    << hex(c.sensors.rateBias) << "," << hex(c.sensors.tipVelocitySigma) << ","
    << hex(c.sensors.tipVelocityBias) << "," << hex(c.sensors.hubVelocitySigma) << ","
    << hex(c.sensors.hubVelocityBias) << "\nseed=" << c.sensors.seed << "\nw=" << hex(c.w1) << ","
    << hex(c.w2) << "\nslew=" << hex(c.slewRateLimit) << "\nlag=" << hex(c.lagTimeConstant)
    << "\nsun=" << v3(c.sunDirection_I) << "\npressure=" << hex(c.pressure)
    << "\nmembrane_srp=" << c.membraneSrp << "\npaper_linear=" << c.paperLinear
    << "\ninitial_modal_rate=" << hex(c.initialModalRate)
    << "\ninitial_euler=" << v3(c.initialEuler) << "\ntarget_euler=" << v3(c.targetEuler)
    << "\ninitial_rate=" << v3(c.initialRate_B) << "\nduration=" << hex(c.duration)
    << "\nintegrator=" << integratorSetting(c) << "\naccuracy=" << hex(c.accuracy)
    << "\noutput_interval=" << hex(c.outputInterval) << "\nstates=" << c.writeStates
    << "\ncheckpoint_interval=" << hex(c.checkpointInterval) << "\nframes=" << c.frames << "\n";
  if (c.actuator.enabled) {
    const VaneActuatorOptions& a = c.actuator;
    t << "vane_actuator=" << hex(a.vaneInertia) << "," << hex(a.motorInertia) << ","
      << hex(a.gearRatio) << "," << hex(a.damping) << "," << hex(a.motorTorqueLimit) << ","
      << hex(a.bandwidthHz) << "," << hex(a.dampingRatio) << "," << hex(a.stepsPerPeriod) << "\n";
  }
  if (c.cmOffset.any())
    t << "cm_offset=" << hex(c.cmOffset.inPlane_B[0]) << "," << hex(c.cmOffset.inPlane_B[1]) << ","
      << hex(c.cmOffset.billow) << "\n";
  return bytesChecksum(t.str());
}

namespace {

// The checksum of a checkpoint's content: the compact text of the document without its
// "checksum" entry. nlohmann::json keeps objects sorted by key and dumps every value in one
// way (all numbers in a checkpoint are integers; doubles are strings), so the text depends on
// the content only, not on the file's layout.
std::string contentChecksum(json document) {
  document.erase("checksum");
  return bytesChecksum(document.dump());
}

}  // namespace

namespace {

json actuationJson(const ActuationRecord& a) {
  std::vector<double> vanes;
  for (const VaneActuationTotals& t : a.vanes)
    vanes.insert(vanes.end(), {t.travel[0], t.travel[1], static_cast<double>(t.seamFlips),
                               t.rateLimitedTime, t.saturatedTime, t.torqueLimitedTime, t.work});
  auto v8 = [](const VaneAngleVector& x) { return hexArray({x.data(), x.data() + 8}); };
  return {{"updates", a.updates},
          {"last_command", v8(a.lastCommand)},
          {"angle", v8(a.angle)},
          {"rate", v8(a.rate)},
          {"vanes", hexArray(vanes)}};
}

}  // namespace

void writeCheckpoint(const std::string& path, const Checkpoint& ck) {
  json j;
  j["format"] =
      "sailsim checkpoint (docs/checkpoints.md); doubles are C99 hex floats; 'checksum' is "
      "the FNV-1a 64 hash of the compact JSON text (sorted keys) without 'checksum'";
  j["format_version"] = kCheckpointFormatVersion;
  j["controller"] = ck.controller;
  j["scenario"] = ck.scenarioName;
  j["scenario_checksum"] = ck.scenarioChecksum;
  j["model_file"] = ck.modelFile;
  j["model_checksum"] = ck.modelChecksum;
  const SavedState& s = ck.state;
  json st;
  st["time"] = hex(s.time);
  st["q"] = hexArray(s.q);
  st["u"] = hexArray(s.u);
  st["z"] = hexArray(s.z);
  st["discrete"] = json::array();
  for (const auto& d : s.discrete)
    st["discrete"].push_back({{"subsystem", d.subsystem},
                              {"index", d.index},
                              {"type", d.type},
                              {"values", hexArray(d.values)}});
  st["configuration"] = s.configuration;
  j["state"] = st;
  j["next_step_size"] = hex(ck.nextStepSize);
  j["csv_rows"] = ck.csvRows;
  j["state_rows"] = ck.stateRows;
  json samples = json::array();
  for (const RunSample& r : ck.samples)
    samples.push_back(hexArray({r.t, r.errDeg, r.b1Speed, r.s1Speed, r.energy}));
  j["samples"] = samples;
  const VaneRateStats& v = ck.vaneStats;
  j["vane_stats"] = {
      {"peak_angle_rate", hex(v.peakAngleRate)},     {"peak_plane_rate", hex(v.peakPlaneRate)},
      {"sum_plane_rate", hex(v.sumPlaneRate)},       {"updates", v.updates},
      {"control_wall_time", hex(v.controlWallTime)}, {"actuation", actuationJson(v.actuation)}};
  const RunStatistics& r = ck.statistics;
  j["statistics"] = {{"steps_taken", r.stepsTaken},
                     {"steps_attempted", r.stepsAttempted},
                     {"error_test_failures", r.errorTestFailures},
                     {"realizations", r.realizations},
                     {"events_handled", r.eventsHandled},
                     {"controller_updates", r.controllerUpdates},
                     {"integration_wall_time", hex(r.integrationWallTime)},
                     {"control_wall_time", hex(r.controlWallTime)},
                     {"output_wall_time", hex(r.outputWallTime)},
                     {"rendering_wall_time", hex(r.renderingWallTime)}};
  j["wall_time"] = hex(ck.wallTime);
  j["resumes"] = ck.resumes;
  j["next_checkpoint_time"] = hex(ck.nextCheckpointTime);
  j["checksum"] = contentChecksum(j);
  writeFileAtomically(path, j.dump(1) + "\n");
}

namespace {

SavedState readSavedState(const Reader& r, const json& st) {
  SavedState s;
  s.time = r.real(r.at(st, "state", "time"), "state.time");
  s.q = r.reals(r.at(st, "state", "q"), "state.q");
  s.u = r.reals(r.at(st, "state", "u"), "state.u");
  s.z = r.reals(r.at(st, "state", "z"), "state.z");
  const json& disc = r.at(st, "state", "discrete");
  if (!disc.is_array()) r.fail("state.discrete", "expected a list");
  for (size_t k = 0; k < disc.size(); ++k) {
    const std::string key = "state.discrete[" + std::to_string(k) + "]";
    SavedDiscreteVariable d;
    d.subsystem = static_cast<int>(r.integer(r.at(disc[k], key, "subsystem"), key + ".subsystem"));
    d.index = static_cast<int>(r.integer(r.at(disc[k], key, "index"), key + ".index"));
    d.type = r.text(r.at(disc[k], key, "type"), key + ".type");
    d.values = r.reals(r.at(disc[k], key, "values"), key + ".values");
    s.discrete.push_back(std::move(d));
  }
  const json& conf = r.at(st, "state", "configuration");
  if (!conf.is_array()) r.fail("state.configuration", "expected a list");
  for (size_t k = 0; k < conf.size(); ++k)
    s.configuration.push_back(r.text(conf[k], "state.configuration[" + std::to_string(k) + "]"));
  return s;
}

void readSamples(const Reader& r, const json& j, Checkpoint& ck) {
  const json& samples = r.at(j, "", "samples");
  if (!samples.is_array()) r.fail("samples", "expected a list");
  for (size_t k = 0; k < samples.size(); ++k) {
    const std::string key = "samples[" + std::to_string(k) + "]";
    const std::vector<double> x = r.reals(samples[k], key);
    if (x.size() != 5) r.fail(key, "expected 5 values (t, error, b1, s1, energy)");
    ck.samples.push_back({x[0], x[1], x[2], x[3], x[4]});
  }
  if (static_cast<int>(ck.samples.size()) != ck.csvRows)
    r.fail("samples", std::to_string(ck.samples.size()) +
                          " samples but csv_rows = " + std::to_string(ck.csvRows));
}

// The actuation record (vane_actuation.h): per vane travel[2], flips, the three times, work.
ActuationRecord readActuation(const Reader& r, const json& a) {
  ActuationRecord rec;
  const std::string k = "vane_stats.actuation";
  rec.updates = r.integer(r.at(a, k, "updates"), k + ".updates");
  auto vec8 = [&](const char* name) {
    const std::vector<double> x = r.reals(r.at(a, k, name), k + "." + name);
    if (x.size() != 8) r.fail(k + "." + name, "expected 8 values");
    return VaneAngleVector(Eigen::Map<const VaneAngleVector>(x.data()));
  };
  rec.lastCommand = vec8("last_command");
  rec.angle = vec8("angle");
  rec.rate = vec8("rate");
  const std::vector<double> t = r.reals(r.at(a, k, "vanes"), k + ".vanes");
  if (t.size() != 28) r.fail(k + ".vanes", "expected 28 values (7 per vane)");
  for (std::size_t v = 0; v < 4; ++v) {
    const double* x = &t[7 * v];
    rec.vanes[v] = {{x[0], x[1]}, static_cast<long>(x[2]), x[3], x[4], x[5], x[6]};
  }
  return rec;
}

VaneRateStats readVaneStats(const Reader& r, const json& v) {
  VaneRateStats vs;
  vs.peakAngleRate = r.real(r.at(v, "vane_stats", "peak_angle_rate"), "vane_stats.peak_angle_rate");
  vs.peakPlaneRate = r.real(r.at(v, "vane_stats", "peak_plane_rate"), "vane_stats.peak_plane_rate");
  vs.sumPlaneRate = r.real(r.at(v, "vane_stats", "sum_plane_rate"), "vane_stats.sum_plane_rate");
  vs.updates = r.integer(r.at(v, "vane_stats", "updates"), "vane_stats.updates");
  vs.controlWallTime =
      r.real(r.at(v, "vane_stats", "control_wall_time"), "vane_stats.control_wall_time");
  if (v.contains("actuation")) vs.actuation = readActuation(r, v["actuation"]);
  return vs;
}

RunStatistics readStatistics(const Reader& r, const json& s) {
  auto count = [&](const char* k) {
    return r.integer(r.at(s, "statistics", k), std::string("statistics.") + k);
  };
  auto seconds = [&](const char* k) {
    return r.real(r.at(s, "statistics", k), std::string("statistics.") + k);
  };
  RunStatistics rs;
  rs.stepsTaken = count("steps_taken");
  rs.stepsAttempted = count("steps_attempted");
  rs.errorTestFailures = count("error_test_failures");
  rs.realizations = count("realizations");
  rs.eventsHandled = count("events_handled");
  rs.controllerUpdates = count("controller_updates");
  rs.integrationWallTime = seconds("integration_wall_time");
  rs.controlWallTime = seconds("control_wall_time");
  rs.outputWallTime = seconds("output_wall_time");
  rs.renderingWallTime = seconds("rendering_wall_time");
  return rs;
}

}  // namespace

Checkpoint readCheckpoint(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw sail::IoError(path + ": cannot open checkpoint: " + std::strerror(errno));
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw sail::InputError(path + ": not a checkpoint (JSON: " + std::string(e.what()) + ")");
  }
  const Reader r(path);
  Checkpoint ck;
  // The content checksum first: nothing of a changed or damaged file is believed (its format
  // version neither: a file that has the entry is checked whatever its version says).
  if (j.is_object() && j.contains("checksum")) {
    const std::string recorded = r.text(j.at("checksum"), "checksum");
    std::string actual;
    try {
      actual = contentChecksum(j);
    } catch (const json::exception& e) {  // e.g. a string that is not UTF-8 any more
      r.fail("checksum", std::string("the content cannot be checked (") + e.what() + ")");
    }
    if (actual != recorded)
      r.fail("checksum",
             "the file records " + recorded + " but its content gives " + actual +
                 ": the checkpoint was changed or damaged after it was written, and a resume "
                 "from it would not continue the original run; nothing was resumed. Resume "
                 "from an intact copy of this checkpoint.json, or run the scenario again "
                 "without --resume");
  }
  ck.formatVersion = static_cast<int>(r.integer(r.at(j, "", "format_version"), "format_version"));
  if (ck.formatVersion != kCheckpointFormatVersion && ck.formatVersion != 1)
    r.fail("format_version", "value " + std::to_string(ck.formatVersion) +
                                 " is not a supported version (1 or " +
                                 std::to_string(kCheckpointFormatVersion) + ")");
  ck.verified = ck.formatVersion >= 2;
  if (ck.verified) {
    if (!j.contains("checksum"))
      r.fail("checksum", "missing: a checkpoint of format_version " +
                             std::to_string(ck.formatVersion) +
                             " carries the checksum of its content, so this one was changed "
                             "after it was written; nothing was resumed");
    ck.scenarioName = r.text(r.at(j, "", "scenario"), "scenario");
  }
  ck.controller = r.text(r.at(j, "", "controller"), "controller");
  ck.scenarioChecksum = r.text(r.at(j, "", "scenario_checksum"), "scenario_checksum");
  ck.modelFile = r.text(r.at(j, "", "model_file"), "model_file");
  ck.modelChecksum = r.text(r.at(j, "", "model_checksum"), "model_checksum");
  ck.state = readSavedState(r, r.at(j, "", "state"));
  ck.nextStepSize = r.real(r.at(j, "", "next_step_size"), "next_step_size");
  ck.csvRows = static_cast<int>(r.integer(r.at(j, "", "csv_rows"), "csv_rows"));
  ck.stateRows = static_cast<int>(r.integer(r.at(j, "", "state_rows"), "state_rows"));
  readSamples(r, j, ck);
  ck.vaneStats = readVaneStats(r, r.at(j, "", "vane_stats"));
  ck.statistics = readStatistics(r, r.at(j, "", "statistics"));
  ck.wallTime = r.real(r.at(j, "", "wall_time"), "wall_time");
  ck.resumes = static_cast<int>(r.integer(r.at(j, "", "resumes"), "resumes"));
  ck.nextCheckpointTime = r.real(r.at(j, "", "next_checkpoint_time"), "next_checkpoint_time");
  if (!std::isfinite(ck.state.time) || ck.csvRows < 0 || ck.stateRows < 0 || !(ck.nextStepSize > 0))
    r.fail("state.time", "the checkpoint's time, row counts or step size are not valid");
  return ck;
}

}  // namespace sail
