#include "sail/fem_export/sail_description.h"

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

#include "sail/common/choices.h"
#include "sail/common/errors.h"
#include "sail/common/yaml_checks.h"
#include "sail/fem_export/scallop.h"

namespace sail {

double SailDescription::boomLength() const { return side / std::sqrt(2.0); }

const ChoiceTable<MembraneEdges>& membraneEdgesNames() {
  static const ChoiceTable<MembraneEdges> t{{MembraneEdges::Straight, "straight"},
                                            {MembraneEdges::Scalloped, "scalloped"}};
  return t;
}
const char* toString(MembraneEdges e) { return membraneEdgesNames().name(e).c_str(); }
const ChoiceTable<CordEdges>& cordEdgesNames() {
  static const ChoiceTable<CordEdges> t{{CordEdges::Outer, "outer"}, {CordEdges::All, "all"}};
  return t;
}
const ChoiceTable<CordAttachment>& cordAttachmentNames() {
  static const ChoiceTable<CordAttachment> t{{CordAttachment::Bonded, "bonded"},
                                             {CordAttachment::Sliding, "sliding"}};
  return t;
}
double SailDescription::vaneArea() const { return 0.5 * vane_leg * vane_leg; }

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

const Range kPositive{0.0, kInf, true, true};
const Range kNonNegative{0.0, kInf, false, true};
const Range kPoisson{0.0, 0.5, true, true};
const Range kCount{1.0, 100000.0, false, false};
// Physical plausibility (issue: 1e300 or 1e-300 passed the positivity checks and failed later
// in the eigen-solver with messages naming no key). Wide enough for any real sail material.
const Range kSide{0.0, 1.0e4, true, false};         // [m] up to a 10 km sail
const Range kYoungs{1.0e3, 1.0e13, false, false};   // [Pa] soft foam .. 8x diamond
const Range kDensity{1.0, 1.0e5, false, false};     // [kg/m^3] aerogel .. 4x osmium
const Range kCordTension{0.0, 1.0e6, true, false};  // [N] up to a 100 t cable
const Range kCordArea{0.0, 1.0, true, false};       // [m^2] up to a 1 m^2 cable
const Range kSagRatio{0.0, 0.25, true, false};      // [-] up to a quarter of the chord
constexpr double kMaxPrestrain = 0.05;              // [-] membranes yield at a few percent

/// Shortest text that reads back as exactly \p v (for the resolved description in model files).
std::string exactNumber(double v) {
  char buf[40];
  for (int prec = 10; prec <= 17; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

// \p v with control characters written as \xNN (for messages).
std::string printable(const std::string& v) {
  std::string o;
  for (const char ch : v) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      o += buf;
    } else {
      o += ch;
    }
  }
  return o;
}

// Every message: "<file>: key '<key>' = <value> [<unit>]: <why>" (InputChecker; unit "-" for a
// number without unit, as the resolved description writes it).
[[noreturn]] void fail(const std::string& source, const std::string& key, const std::string& value,
                       const std::string& unit, const std::string& why) {
  InputChecker(source).fail(key, value, unit, why);
}

void checkValue(const std::string& source, const std::string& key, double v,
                const std::string& unit, const Range& r) {
  InputChecker(source).checkRange(key, v, r, unit);
}

/// Reads one scalar key of a map, if present, into \p out.
class MapReader {
 public:
  MapReader(const YAML::Node& node, std::string prefix, std::string source,
            std::set<std::string> allowed)
      : node_(node),
        prefix_(std::move(prefix)),
        source_(std::move(source)),
        allowed_(std::move(allowed)) {
    if (!node_.IsMap()) InputChecker(source_).fail(prefix_, "must be a map");
    for (const auto& kv : node_) {
      // A complex key ("? a: 1" or "[a, b]: 1") is not a name (found by fuzz/).
      if (!kv.first.IsScalar())
        throw InputError(source_ + ": " +
                         (prefix_.empty() ? "top level" : "key '" + prefix_ + "'") +
                         ": keys must be plain names; got a " +
                         (kv.first.IsMap()        ? "mapping"
                          : kv.first.IsSequence() ? "list"
                                                  : "null") +
                         " as a key at line " + std::to_string(kv.first.Mark().line + 1));
      const std::string k = kv.first.as<std::string>();
      if (!allowed_.count(k)) {
        std::string list;
        for (const auto& a : allowed_) list += (list.empty() ? "" : ", ") + a;
        throw InputError(source_ + ": unknown key '" + full(k) + "' (allowed here: " + list + ")");
      }
    }
  }

  std::string full(const std::string& k) const { return prefix_.empty() ? k : prefix_ + "." + k; }
  YAML::Node child(const std::string& k) const { return node_[k]; }
  bool has(const std::string& k) const { return static_cast<bool>(node_[k]); }

  void real(const std::string& k, double& out, const std::string& unit, const Range& r) const {
    if (!has(k)) return;
    const YAML::Node n = node_[k];
    double v = 0;
    try {
      if (!n.IsScalar()) throw YAML::Exception(YAML::Mark(), "not a scalar");
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(source_, full(k), text(n), unit, "not a number; valid range " + r.str());
    }
    checkValue(source_, full(k), v, unit, r);
    out = v;
  }

  void integer(const std::string& k, int& out, const Range& r) const {
    if (!has(k)) return;
    const YAML::Node n = node_[k];
    double v = 0;
    try {
      if (!n.IsScalar()) throw YAML::Exception(YAML::Mark(), "not a scalar");
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(source_, full(k), text(n), "-", "not a number; valid range " + r.str());
    }
    if (std::floor(v) != v)
      fail(source_, full(k), text(n), "-", "not an integer; valid range " + r.str());
    checkValue(source_, full(k), v, "-", r);
    out = static_cast<int>(v);
  }

  void boolean(const std::string& k, bool& out) const {
    if (!has(k)) return;
    try {
      out = node_[k].as<bool>();
    } catch (const YAML::Exception&) {
      fail(source_, full(k), text(node_[k]), "-", "not a boolean; valid values true, false");
    }
  }

  // One line of printable text: a control character (a carriage return, a tab, ...) would not
  // survive the round trip through the resolved YAML that model files record (the fuzzer found
  // a name ending in "\r") and has no place in a name that ends up in file names and titles.
  void string(const std::string& k, std::string& out) const {
    if (!has(k)) return;
    if (!node_[k].IsScalar()) fail(source_, full(k), text(node_[k]), "-", "not a string");
    const std::string v = node_[k].as<std::string>();
    for (std::size_t i = 0; i < v.size(); ++i) {
      const unsigned char c = static_cast<unsigned char>(v[i]);
      if (c < 0x20 || c == 0x7f) {
        char code[8];
        std::snprintf(code, sizeof code, "0x%02x", c);
        fail(source_, full(k), "'" + printable(v) + "'", "-",
             std::string("contains the control character ") + code + " at position " +
                 std::to_string(i + 1) + "; a name is one line of printable text");
      }
    }
    out = v;
  }

  // One of the names of \p table ("did you mean" for a near miss).
  template <class E>
  void choice(const std::string& k, E& out, const ChoiceTable<E>& table) const {
    if (!has(k)) return;
    std::string v;
    string(k, v);
    if (const auto e = table.find(v)) {
      out = *e;
      return;
    }
    fail(source_, full(k), "'" + v + "'", "-",
         "valid values " + joinNames(table.names()) + didYouMean(v, table.names()));
  }

  void vector3(const std::string& k, Eigen::Vector3d& out, const std::string& unit,
               const Range& r) const {
    if (!has(k)) return;
    const YAML::Node n = node_[k];
    if (!n.IsSequence() || n.size() != 3)
      fail(source_, full(k), text(n), unit, "expected a list of 3 numbers, each in " + r.str());
    for (int i = 0; i < 3; ++i) {
      double v = 0;
      try {
        v = n[i].as<double>();
      } catch (const YAML::Exception&) {
        fail(source_, full(k) + "[" + std::to_string(i) + "]", text(n[i]), unit,
             "not a number; valid range " + r.str());
      }
      checkValue(source_, full(k) + "[" + std::to_string(i) + "]", v, unit, r);
      out[i] = v;
    }
  }

 private:
  static std::string text(const YAML::Node& n) {
    if (n.IsScalar()) return "'" + n.Scalar() + "'";
    YAML::Emitter e;
    e << YAML::Flow << n;
    return e.c_str();
  }
  YAML::Node node_;
  std::string prefix_;
  std::string source_;
  std::set<std::string> allowed_;
};

/// The largest sag ratio of one edge kind that leaves kMinScallopCornerAngle at every corner,
/// the other kept (bisection on the corner angles of calcScallopLoads).
double maxSagRatio(SailDescription s, bool outer) {
  double lo = 0, hi = kSagRatio.hi;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (outer ? s.scallop.outer_sag_ratio : s.scallop.boom_sag_ratio) = mid;
    const ScallopLoads l = calcScallopLoads(s);
    (std::min(l.tip_corner_angle, l.hub_corner_angle) >= kMinScallopCornerAngle ? lo : hi) = mid;
  }
  return lo;
}

/// The scalloped family's own checks: arcs that cross (or leave slivers at the corners), a
/// stress the membrane cannot carry, booms that buckle under the cords' pull.
void validateScallop(const SailDescription& s) {
  const std::string& src = s.source_file;
  const ScallopDescription& c = s.scallop;
  checkValue(src, "membrane.element_size", s.membrane.element_size, "m",
             Range{0.0, s.side / 8, true, false});
  checkValue(src, "scallop.boom_sag_ratio", c.boom_sag_ratio, "-", kSagRatio);
  checkValue(src, "scallop.outer_sag_ratio", c.outer_sag_ratio, "-", kSagRatio);
  checkValue(src, "scallop.stress", c.stress, "Pa", kPositive);
  checkValue(src, "scallop.cord_tension", c.cord_tension, "N",
             Range{0.0, kCordTension.hi, false, false});
  checkValue(src, "scallop.cord_area", c.cord_area, "m^2", kCordArea);
  checkValue(src, "scallop.cord_youngs_modulus", c.cord_youngs_modulus, "Pa", kYoungs);
  checkValue(src, "scallop.cord_density", c.cord_density, "kg/m^3", kDensity);
  if (s.edge_cord.enabled)
    fail(src, "edge_cord.enabled", "true", "-",
         "the scalloped family has its own cords on every arc (section scallop); edge_cord "
         "belongs to the straight family");
  const ScallopLoads l = calcScallopLoads(s);
  const double deg = 180 / kPi;
  if (std::min(l.tip_corner_angle, l.hub_corner_angle) < kMinScallopCornerAngle) {
    const bool tip = l.tip_corner_angle <= l.hub_corner_angle;
    const bool outer = tip && c.outer_sag_ratio >= c.boom_sag_ratio;
    fail(src, outer ? "scallop.outer_sag_ratio" : "scallop.boom_sag_ratio",
         formatNumber(outer ? c.outer_sag_ratio : c.boom_sag_ratio), "-",
         std::string("the arcs cross: they leave ") + (tip ? "each boom tip" : "the hub") +
             " into the membrane and only " +
             formatNumber(std::round((tip ? l.tip_corner_angle : l.hub_corner_angle) * deg * 10) /
                          10) +
             " deg of the " + (tip ? "45" : "90") + " deg corner is left (at least " +
             formatNumber(std::round(kMinScallopCornerAngle * deg)) +
             " deg must be); valid range (0, " + formatNumber(maxSagRatio(s, outer)) +
             "] with the other sag ratio as given");
  }
  const std::string skey = c.cord_tension > 0 ? "scallop.cord_tension" : "scallop.stress";
  const double sval = c.cord_tension > 0 ? c.cord_tension : c.stress;
  const std::string sunit = c.cord_tension > 0 ? "N" : "Pa";
  if (l.stress > kMaxPrestrain * s.membrane.youngs_modulus)
    fail(src, skey, formatNumber(sval), sunit,
         "physical check failed: the membrane stress " + formatNumber(l.stress) +
             " Pa is a pre-strain of " + formatNumber(l.stress / s.membrane.youngs_modulus) +
             ", above " + formatNumber(kMaxPrestrain) + " (a membrane yields at a few percent)");
  if (l.boom_compression >= l.euler_load_free_tip)
    fail(src, skey, formatNumber(sval), sunit,
         "physical check failed: the four cords that meet at each boom tip (" +
             formatNumber(l.outer_cord_tension) + " N outer, " + formatNumber(l.boom_cord_tension) +
             " N beside the booms, at a membrane stress of " + formatNumber(l.stress) +
             " Pa) compress each boom with " + formatNumber(l.boom_compression) +
             " N, at or above its free-tip Euler load pi^2 E I / (4 L_b^2) = " +
             formatNumber(l.euler_load_free_tip) + " N: the booms buckle; valid range (0, " +
             formatNumber(sval * l.euler_load_free_tip / l.boom_compression) +
             ") for these booms and sag ratios (deeper sags lower the cord tensions)");
}

}  // namespace

void validateSailDescription(const SailDescription& s) {
  const std::string& src = s.source_file;
  checkValue(src, "sail.side", s.side, "m", kSide);
  checkValue(src, "boom.elements", s.boom.elements, "-", kCount);
  checkValue(src, "boom.area", s.boom.area, "m^2", kPositive);
  checkValue(src, "boom.second_moment", s.boom.second_moment, "m^4", kPositive);
  checkValue(src, "boom.torsion_constant", s.boom.torsion_constant, "m^4", kPositive);
  checkValue(src, "boom.youngs_modulus", s.boom.youngs_modulus, "Pa", kYoungs);
  checkValue(src, "boom.poisson_ratio", s.boom.poisson_ratio, "-", kPoisson);
  checkValue(src, "boom.density", s.boom.density, "kg/m^3", kDensity);
  if (!s.scalloped()) checkValue(src, "membrane.divisions", s.membrane.divisions, "-", kCount);
  checkValue(src, "membrane.thickness", s.membrane.thickness, "m", kPositive);
  checkValue(src, "membrane.youngs_modulus", s.membrane.youngs_modulus, "Pa", kYoungs);
  checkValue(src, "membrane.poisson_ratio", s.membrane.poisson_ratio, "-", kPoisson);
  checkValue(src, "membrane.density", s.membrane.density, "kg/m^3", kDensity);
  checkValue(src, "pretension.centroid_von_mises", s.centroid_von_mises, "Pa", kPositive);
  checkValue(src, "pretension.corner_force_scale", s.corner_force_scale, "N/m", kNonNegative);
  checkValue(src, "edge_cord.tension", s.edge_cord.tension, "N", kCordTension);
  checkValue(src, "edge_cord.area", s.edge_cord.area, "m^2", kCordArea);
  checkValue(src, "edge_cord.youngs_modulus", s.edge_cord.youngs_modulus, "Pa", kYoungs);
  checkValue(src, "edge_cord.density", s.edge_cord.density, "kg/m^3", kDensity);
  checkValue(src, "hub.mass", s.hub_mass, "kg", kPositive);
  for (int i = 0; i < 3; ++i)
    checkValue(src, "hub.inertia[" + std::to_string(i) + "]", s.hub_inertia[i], "kg m^2",
               kPositive);
  checkValue(src, "vanes.mass", s.vane_mass, "kg", kNonNegative);
  for (int i = 0; i < 3; ++i)
    checkValue(src, "vanes.inertia[" + std::to_string(i) + "]", s.vane_inertia[i], "kg m^2",
               kNonNegative);
  checkValue(src, "vanes.leg", s.vane_leg, "m", kPositive);
  checkValue(src, "srp.pressure", s.srp_pressure, "N/m^2", kPositive);
  // The pre-stress target must be a stress the membrane can carry: strain sigma / E below
  // kMaxPrestrain (the paper's 6895 Pa on 2.48 GPa is a strain of 2.8e-6).
  if (s.centroid_von_mises > kMaxPrestrain * s.membrane.youngs_modulus)
    fail(src, "pretension.centroid_von_mises", formatNumber(s.centroid_von_mises), "Pa",
         "physical check failed: the pre-strain sigma / membrane.youngs_modulus = " +
             formatNumber(s.centroid_von_mises / s.membrane.youngs_modulus) + " exceeds " +
             formatNumber(kMaxPrestrain) +
             " (a membrane yields at a few percent); valid range (0, " +
             formatNumber(kMaxPrestrain * s.membrane.youngs_modulus) + "] for this membrane");
  // A vane longer than the boom, or a membrane thinner than a boom is long by 1e12, is a typo.
  if (s.vane_leg > s.boomLength())
    fail(src, "vanes.leg", formatNumber(s.vane_leg), "m",
         "longer than the boom; valid range (0, " + formatNumber(s.boomLength()) + "]");
  if (s.scalloped()) validateScallop(s);
}

namespace {
SailDescription parseSailDescriptionImpl(const std::string& yaml_text, const std::string& source);
}  // namespace

SailDescription parseSailDescription(const std::string& yaml_text, const std::string& source) {
  try {
    return parseSailDescriptionImpl(yaml_text, source);
  } catch (const YAML::Exception& e) {
    // Every access is checked; this is the net for a shape no check foresaw.
    throw InputError(source + ": unexpected YAML structure: " + e.what());
  }
}

namespace {

// The document as a mapping of sections (a clear error for an empty file, a list or a scalar).
YAML::Node loadSailYaml(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw InputError(source + ": not valid YAML: " + e.what());
  }
  checkYamlDuplicateKeys(yaml_text, source);
  // An empty or comment-only file would otherwise build the paper sail without saying so.
  if (!root || root.IsNull())
    throw InputError(source +
                     ": the sail description is empty (no keys, only comments or nothing); "
                     "expected a mapping of sections (name, sail, boom, membrane, pretension, "
                     "hub, vanes, srp), see fem_export/sails/paper_150m.yaml");
  if (!root.IsMap())
    throw InputError(
        source +
        ": the top level must be a mapping of sections (name, sail, boom, "
        "membrane, pretension, hub, vanes, srp), got " +
        (root.IsSequence() ? std::string("a list") : "the scalar '" + root.Scalar() + "'"));
  return root;
}

// membrane.edges: straight (default) or scalloped; the keys of the other family are refused.
void readMembraneEdges(const MapReader& r, const std::string& source, SailDescription& s) {
  r.choice("edges", s.membrane.edges, membraneEdgesNames());
  const bool scal = s.scalloped();
  if (scal && r.has("divisions"))
    fail(source, "membrane.divisions", "given", "-",
         "membrane.edges is scalloped, whose gmsh mesh is set by membrane.element_size [m]; "
         "membrane.divisions belongs to the straight family");
  if (!scal && r.has("element_size"))
    fail(source, "membrane.element_size", "given", "m",
         "belongs to the scalloped family (membrane.edges: scalloped); the straight family's "
         "mesh is set by membrane.divisions");
}

// Section scallop (membrane.edges: scalloped only).
void readScallop(const MapReader& top, const std::string& source, SailDescription& s) {
  if (!top.has("scallop")) return;
  if (!s.scalloped())
    throw InputError(source +
                     ": section 'scallop' is given but membrane.edges is straight; "
                     "set membrane.edges: scalloped or remove the section");
  const MapReader r(top.child("scallop"), "scallop", source,
                    {"boom_sag_ratio", "outer_sag_ratio", "stress", "cord_tension", "cord_area",
                     "cord_youngs_modulus", "cord_density"});
  ScallopDescription& c = s.scallop;
  r.real("boom_sag_ratio", c.boom_sag_ratio, "-", kSagRatio);
  r.real("outer_sag_ratio", c.outer_sag_ratio, "-", kSagRatio);
  if (r.has("stress") && r.has("cord_tension"))
    fail(source, "scallop.cord_tension", "given", "N",
         "give either scallop.stress (the membrane stress) or scallop.cord_tension (the outer "
         "cords' tension, which sets it), not both");
  r.real("stress", c.stress, "Pa", kPositive);
  r.real("cord_tension", c.cord_tension, "N", kCordTension);
  r.real("cord_area", c.cord_area, "m^2", kCordArea);
  r.real("cord_youngs_modulus", c.cord_youngs_modulus, "Pa", kYoungs);
  r.real("cord_density", c.cord_density, "kg/m^3", kDensity);
}

// The structural sections: sail, boom, membrane, pretension, edge_cord.
void readStructure(const MapReader& top, const std::string& source, SailDescription& s) {
  if (top.has("sail")) {
    const MapReader r(top.child("sail"), "sail", source, {"side"});
    r.real("side", s.side, "m", kSide);
  }
  if (top.has("boom")) {
    const MapReader r(top.child("boom"), "boom", source,
                      {"elements", "area", "second_moment", "torsion_constant", "youngs_modulus",
                       "poisson_ratio", "density"});
    r.integer("elements", s.boom.elements, kCount);
    r.real("area", s.boom.area, "m^2", kPositive);
    r.real("second_moment", s.boom.second_moment, "m^4", kPositive);
    s.boom.torsion_constant = 2.0 * s.boom.second_moment;  // thin tube unless given
    r.real("torsion_constant", s.boom.torsion_constant, "m^4", kPositive);
    r.real("youngs_modulus", s.boom.youngs_modulus, "Pa", kYoungs);
    r.real("poisson_ratio", s.boom.poisson_ratio, "-", kPoisson);
    r.real("density", s.boom.density, "kg/m^3", kDensity);
  }
  if (top.has("membrane")) {
    const MapReader r(top.child("membrane"), "membrane", source,
                      {"edges", "divisions", "element_size", "thickness", "youngs_modulus",
                       "poisson_ratio", "density"});
    readMembraneEdges(r, source, s);
    r.integer("divisions", s.membrane.divisions, kCount);
    r.real("element_size", s.membrane.element_size, "m", kPositive);
    r.real("thickness", s.membrane.thickness, "m", kPositive);
    r.real("youngs_modulus", s.membrane.youngs_modulus, "Pa", kYoungs);
    r.real("poisson_ratio", s.membrane.poisson_ratio, "-", kPoisson);
    r.real("density", s.membrane.density, "kg/m^3", kDensity);
  }
  if (top.has("pretension") && s.scalloped())
    throw InputError(source +
                     ": section 'pretension' is given but membrane.edges is scalloped, "
                     "whose pre-stress is the uniform scallop.stress (or scallop.cord_tension); "
                     "remove the section");
  if (top.has("pretension")) {
    const MapReader r(top.child("pretension"), "pretension", source,
                      {"centroid_von_mises", "corner_force_scale", "tension_field"});
    r.real("centroid_von_mises", s.centroid_von_mises, "Pa", kPositive);
    r.real("corner_force_scale", s.corner_force_scale, "N/m", kNonNegative);
    r.boolean("tension_field", s.tension_field);
  }
  if (top.has("edge_cord")) {
    const MapReader r(
        top.child("edge_cord"), "edge_cord", source,
        {"enabled", "edges", "attachment", "tension", "area", "youngs_modulus", "density"});
    r.boolean("enabled", s.edge_cord.enabled);
    // Read (and checked) also when the cords are off, so that a typo does not wait for the day
    // they are on.
    r.choice("edges", s.edge_cord.edges, cordEdgesNames());
    r.choice("attachment", s.edge_cord.attachment, cordAttachmentNames());
    r.real("tension", s.edge_cord.tension, "N", kCordTension);
    r.real("area", s.edge_cord.area, "m^2", kCordArea);
    r.real("youngs_modulus", s.edge_cord.youngs_modulus, "Pa", kYoungs);
    r.real("density", s.edge_cord.density, "kg/m^3", kDensity);
  }
}

// The rigid parts and the environment: hub, vanes, srp.
void readMassesAndSrp(const MapReader& top, const std::string& source, SailDescription& s) {
  if (top.has("hub")) {
    const MapReader r(top.child("hub"), "hub", source, {"mass", "inertia"});
    r.real("mass", s.hub_mass, "kg", kPositive);
    r.vector3("inertia", s.hub_inertia, "kg m^2", kPositive);
  }
  if (top.has("vanes")) {
    const MapReader r(top.child("vanes"), "vanes", source, {"mass", "inertia", "leg"});
    r.real("mass", s.vane_mass, "kg", kNonNegative);
    r.vector3("inertia", s.vane_inertia, "kg m^2", kNonNegative);
    r.real("leg", s.vane_leg, "m", kPositive);
  }
  if (top.has("srp")) {
    const MapReader r(top.child("srp"), "srp", source, {"pressure"});
    r.real("pressure", s.srp_pressure, "N/m^2", kPositive);
  }
}

// The keys the document did not give (their defaults were used).
void recordDefaultsUsed(const YAML::Node& root, SailDescription& s) {
  for (const SailEntry& e : sailDescriptionEntries(s)) {
    const auto dot = e.key.find('.');
    const YAML::Node sec = dot == std::string::npos ? root : root[e.key.substr(0, dot)];
    const bool given = dot == std::string::npos ? static_cast<bool>(root[e.key])
                                                : sec && sec.IsMap() && sec[e.key.substr(dot + 1)];
    if (!given) s.defaults_used.push_back(e.key);
  }
}

SailDescription parseSailDescriptionImpl(const std::string& yaml_text, const std::string& source) {
  SailDescription s;
  s.source_file = source;
  s.source_text = yaml_text;
  const YAML::Node root = loadSailYaml(yaml_text, source);
  const MapReader top(root, "", source,
                      {"name", "description", "sail", "boom", "membrane", "pretension", "edge_cord",
                       "scallop", "hub", "vanes", "srp"});
  top.string("name", s.name);
  readStructure(top, source, s);
  readScallop(top, source, s);
  readMassesAndSrp(top, source, s);
  validateSailDescription(s);
  recordDefaultsUsed(root, s);
  return s;
}
}  // namespace

std::vector<SailEntry> sailDescriptionEntries(const SailDescription& s) {
  auto vec = [](const Eigen::Vector3d& v) {
    return "[" + exactNumber(v[0]) + ", " + exactNumber(v[1]) + ", " + exactNumber(v[2]) + "]";
  };
  auto num = [](double v) { return exactNumber(v); };
  std::vector<SailEntry> out{
      {"name", s.name, "-"},
      {"sail.side", num(s.side), "m"},
      {"boom.elements", std::to_string(s.boom.elements), "-"},
      {"boom.area", num(s.boom.area), "m^2"},
      {"boom.second_moment", num(s.boom.second_moment), "m^4"},
      {"boom.torsion_constant", num(s.boom.torsion_constant), "m^4"},
      {"boom.youngs_modulus", num(s.boom.youngs_modulus), "Pa"},
      {"boom.poisson_ratio", num(s.boom.poisson_ratio), "-"},
      {"boom.density", num(s.boom.density), "kg/m^3"},
  };
  // A straight-edged sail resolves exactly as before the scalloped family existed.
  if (s.scalloped())
    out.insert(out.end(), {{"membrane.edges", "scalloped", "-"},
                           {"membrane.element_size", num(s.membrane.element_size), "m"}});
  else
    out.push_back({"membrane.divisions", std::to_string(s.membrane.divisions), "-"});
  out.insert(out.end(), {
                            {"membrane.thickness", num(s.membrane.thickness), "m"},
                            {"membrane.youngs_modulus", num(s.membrane.youngs_modulus), "Pa"},
                            {"membrane.poisson_ratio", num(s.membrane.poisson_ratio), "-"},
                            {"membrane.density", num(s.membrane.density), "kg/m^3"},
                        });
  if (s.scalloped()) {
    const ScallopDescription& c = s.scallop;
    out.insert(out.end(), {{"scallop.boom_sag_ratio", num(c.boom_sag_ratio), "-"},
                           {"scallop.outer_sag_ratio", num(c.outer_sag_ratio), "-"}});
    if (c.cord_tension > 0)
      out.push_back({"scallop.cord_tension", num(c.cord_tension), "N"});
    else
      out.push_back({"scallop.stress", num(c.stress), "Pa"});
    out.insert(out.end(), {{"scallop.cord_area", num(c.cord_area), "m^2"},
                           {"scallop.cord_youngs_modulus", num(c.cord_youngs_modulus), "Pa"},
                           {"scallop.cord_density", num(c.cord_density), "kg/m^3"}});
  } else {
    out.insert(out.end(), {
                              {"pretension.centroid_von_mises", num(s.centroid_von_mises), "Pa"},
                              {"pretension.corner_force_scale", num(s.corner_force_scale), "N/m"},
                              {"pretension.tension_field", s.tension_field ? "true" : "false", "-"},
                          });
  }
  // The edge-cord section only when the cords are on: a sail without them resolves (and so
  // writes its model file and cache entry) exactly as before the option existed.
  if (s.edge_cord.enabled) {
    const EdgeCordDescription& c = s.edge_cord;
    out.insert(out.end(), {{"edge_cord.enabled", "true", "-"},
                           {"edge_cord.edges", cordEdgesNames().name(c.edges), "-"},
                           {"edge_cord.attachment", cordAttachmentNames().name(c.attachment), "-"},
                           {"edge_cord.tension", num(c.tension), "N"},
                           {"edge_cord.area", num(c.area), "m^2"},
                           {"edge_cord.youngs_modulus", num(c.youngs_modulus), "Pa"},
                           {"edge_cord.density", num(c.density), "kg/m^3"}});
  }
  out.insert(out.end(), {
                            {"hub.mass", num(s.hub_mass), "kg"},
                            {"hub.inertia", vec(s.hub_inertia), "kg m^2"},
                            {"vanes.mass", num(s.vane_mass), "kg"},
                            {"vanes.inertia", vec(s.vane_inertia), "kg m^2"},
                            {"vanes.leg", num(s.vane_leg), "m"},
                            {"srp.pressure", num(s.srp_pressure), "N/m^2"},
                        });
  return out;
}

std::string resolvedSailYaml(const SailDescription& s) {
  YAML::Emitter e;
  e << YAML::BeginMap;
  std::string section;
  for (const SailEntry& x : sailDescriptionEntries(s)) {
    const auto dot = x.key.find('.');
    if (dot == std::string::npos) {
      e << YAML::Key << x.key << YAML::Value << x.value;
      continue;
    }
    const std::string sec = x.key.substr(0, dot);
    if (sec != section) {
      if (!section.empty()) e << YAML::EndMap;
      e << YAML::Key << sec << YAML::Value << YAML::BeginMap;
      section = sec;
    }
    e << YAML::Key << x.key.substr(dot + 1) << YAML::Value;
    if (!x.value.empty() && x.value[0] == '[')
      e << YAML::Flow << YAML::Load(x.value);
    else
      e << x.value;
  }
  if (!section.empty()) e << YAML::EndMap;
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

std::string describeDefaultsUsed(const SailDescription& s) {
  if (s.defaults_used.empty()) return "";
  std::string out;
  for (const SailEntry& e : sailDescriptionEntries(s))
    for (const std::string& k : s.defaults_used)
      if (k == e.key)
        out += (out.empty() ? "" : ", ") + e.key + " = " + e.value +
               (e.unit == "-" ? "" : " " + e.unit);
  return out;
}

double estimateFemNodes(const SailDescription& s) {
  if (s.scalloped()) {
    // Equilateral triangles of side h: area sqrt(3)/4 h^2, about two triangles per node.
    const double h = s.membrane.element_size;
    return calcScallopLoads(s).membrane_area / (std::sqrt(3.0) / 4 * h * h) / 2 +
           4.0 * s.boom.elements + 1.0;
  }
  const double nd = s.membrane.divisions;
  // Four quadrant triangles of (nd+1)(nd+2)/2 grid points (edges shared with the booms) plus
  // the boom nodes.
  return 4.0 * (nd + 1.0) * (nd + 2.0) / 2.0 + 4.0 * s.boom.elements + 1.0;
}

double estimateFemMemoryBytes(const SailDescription& s) {
  return kFemBytesPerNode * estimateFemNodes(s);
}

void checkFemFitsInMemory(const SailDescription& s, double available_bytes) {
  const double need = estimateFemMemoryBytes(s);
  if (need <= available_bytes) return;
  auto gb = [](double b) { return formatNumber(std::round(b / 1e9 * 10) / 10) + " GB"; };
  const bool membrane = s.scalloped()
                            ? estimateFemNodes(s) > 8.0 * s.boom.elements
                            : 4.0 * s.membrane.divisions * s.membrane.divisions > s.boom.elements;
  const std::string key = !membrane       ? "boom.elements"
                          : s.scalloped() ? "membrane.element_size"
                                          : "membrane.divisions";
  const std::string value = !membrane       ? std::to_string(s.boom.elements)
                            : s.scalloped() ? formatNumber(s.membrane.element_size)
                                            : std::to_string(s.membrane.divisions);
  InputChecker(s.source_file)
      .fail(key, value, "",
            "the finite-element model would have about " +
                formatNumber(std::round(estimateFemNodes(s))) + " nodes and need about " +
                gb(need) + " of memory, more than the " + gb(available_bytes) +
                " this machine has; " +
                (s.scalloped() ? "use a larger element size (memory grows with 1 / h^2)"
                               : "use fewer divisions (memory grows with divisions^2)"));
}

double physicalMemoryBytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return std::numeric_limits<double>::infinity();
  return static_cast<double>(pages) * static_cast<double>(page);
}

SailDescription loadSailDescription(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec))
    throw InputError(path + ": is a directory, expected a sail description file (YAML)");
  if (!in) throw IoError(path + ": cannot open the sail description file");
  std::ostringstream os;
  os << in.rdbuf();
  if (in.bad()) throw IoError(path + ": error reading the sail description file");
  return parseSailDescription(os.str(), path);
}

}  // namespace sail
