#include "sail/scenarios/scenario_faults.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>

#include "sail/common/choices.h"
#include "sail/common/errors.h"

namespace sail {
namespace {

const std::vector<std::string>& keysOf(FaultKind kind) {
  static const std::vector<std::string> vane{"kind", "vane", "time_s"},
      stuckAt{"kind", "vane", "time_s", "angles_deg"}, axis{"kind", "vane", "time_s", "axis"},
      rate{"kind", "time_s"}, bias{"kind", "time_s", "bias_deg"};
  switch (kind) {
    case FaultKind::StuckAt:
      return stuckAt;
    case FaultKind::AxisStuck:
      return axis;
    case FaultKind::RateDropout:
      return rate;
    case FaultKind::AttitudeBias:
      return bias;
    default:
      return vane;
  }
}

std::string text(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

class FaultReader {
 public:
  FaultReader(const YAML::Node& entry, const InputChecker& in, std::string prefix)
      : entry_(entry), in_(in), prefix_(std::move(prefix)) {}

  YAML::Node need(const std::string& key) const {
    const YAML::Node n = entry_[key];
    if (!n) in_.fail(prefix_ + key, "missing (" + what_ + " needs " + joinNames(keys_) + ")");
    return n;
  }
  double number(const std::string& key, const std::string& unit) const {
    const YAML::Node n = need(key);
    try {
      return n.as<double>();
    } catch (const YAML::Exception&) {
      in_.fail(prefix_ + key, "'" + text(n) + "'", unit, "not a number");
    }
  }
  int integer(const std::string& key, int lo, int hi) const {
    const YAML::Node n = need(key);
    try {
      const int v = n.as<int>();
      in_.checkRange(prefix_ + key, v, Range{double(lo), double(hi)});
      return v;
    } catch (const YAML::Exception&) {
      in_.fail(prefix_ + key, "'" + text(n) + "'", "",
               "not an integer; valid range " + Range{double(lo), double(hi)}.str());
    }
  }
  template <int N>
  Eigen::Matrix<double, N, 1> list(const std::string& key, double lo, double hi) const {
    const YAML::Node n = need(key);
    if (!n.IsSequence() || n.size() != N)
      in_.fail(prefix_ + key, "'" + text(n) + "'", "deg",
               "must be a list of " + std::to_string(N) + " numbers");
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) {
      const std::string k = prefix_ + key + "[" + std::to_string(i) + "]";
      try {
        v[i] = n[i].as<double>();
      } catch (const YAML::Exception&) {
        in_.fail(k, "'" + text(n[i]) + "'", "deg", "not a number");
      }
      in_.checkRange(k, v[i], Range{lo, hi}, "deg");
    }
    return v;
  }
  void setKind(FaultKind kind) {
    keys_ = keysOf(kind);
    what_ = "kind " + faultKinds().name(kind);
    for (const auto& kv : entry_) {
      const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : text(kv.first);
      if (std::find(keys_.begin(), keys_.end(), k) == keys_.end())
        in_.fail(prefix_ + k, "unknown key for " + what_ + didYouMean(k, keys_) +
                                  " (valid: " + joinNames(keys_) + ")");
    }
  }

 private:
  const YAML::Node& entry_;
  const InputChecker& in_;
  std::string prefix_;
  std::vector<std::string> keys_;
  std::string what_;
};

FaultSpec parseOne(const YAML::Node& e, const InputChecker& in, size_t i, double duration) {
  const std::string prefix = "faults[" + std::to_string(i) + "].";
  if (!e.IsMap())
    in.fail("faults[" + std::to_string(i) + "]",
            "must be a mapping such as {vane: 2, kind: stuck, time_s: 3000}");
  FaultReader r(e, in, prefix);
  const YAML::Node k = e["kind"];
  if (!k || !k.IsScalar())
    in.fail(prefix + "kind", "missing; one of " + joinNames(faultKinds().names()));
  FaultSpec f;
  f.kind = faultKinds().parse(k.Scalar(), in.source() + ": key '" + prefix + "kind'");
  r.setKind(f.kind);
  f.time = r.number("time_s", "s");
  if (!(f.time >= 0 && f.time < duration))
    in.fail(prefix + "time_s", formatNumber(f.time), "s",
            "outside the run: valid range [0, " + formatNumber(duration) +
                ") s (simulation.duration_s)");
  if (isVaneFault(f.kind)) f.vane = r.integer("vane", 1, kNumVanes);
  if (f.kind == FaultKind::StuckAt) f.angles = r.list<2>("angles_deg", -90, 90) * kDegToRad;
  if (f.kind == FaultKind::AxisStuck) f.axis = r.integer("axis", 1, 2);
  if (f.kind == FaultKind::AttitudeBias) {
    f.bias = r.list<3>("bias_deg", -180, 180) * kDegToRad;
    if (f.bias.norm() > kPi)
      in.fail(prefix + "bias_deg", formatNumber(f.bias.norm() * kRadToDeg), "deg",
              "the rotation vector's magnitude must be at most 180 deg");
  }
  return f;
}

}  // namespace

std::vector<FaultSpec> parseFaults(const YAML::Node& node, const std::string& source,
                                   double duration) {
  const InputChecker in(source);
  std::vector<FaultSpec> out;
  if (!node || node.IsNull()) return out;
  if (!node.IsSequence())
    in.fail("faults", "must be a list such as [{vane: 2, kind: stuck, time_s: 3000}]");
  for (size_t i = 0; i < node.size(); ++i) out.push_back(parseOne(node[i], in, i, duration));
  validateFaults(out, duration, source + ": key 'faults':");  // one fault per vane, ...
  return out;
}

nlohmann::json faultsJson(const std::vector<FaultSpec>& faults) {
  nlohmann::json a = nlohmann::json::array();
  for (const FaultSpec& f : faults) {
    nlohmann::json j;
    j["kind"] = faultKinds().name(f.kind);
    if (isVaneFault(f.kind)) j["vane"] = f.vane;
    j["time_s"] = f.time;
    if (f.kind == FaultKind::StuckAt)
      j["angles_deg"] = {f.angles[0] * kRadToDeg, f.angles[1] * kRadToDeg};
    if (f.kind == FaultKind::AxisStuck) j["axis"] = f.axis;
    if (f.kind == FaultKind::AttitudeBias)
      j["bias_deg"] = {f.bias[0] * kRadToDeg, f.bias[1] * kRadToDeg, f.bias[2] * kRadToDeg};
    a.push_back(j);
  }
  return a;
}

}  // namespace sail
