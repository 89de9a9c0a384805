// Readers for CalculiX input decks (a subset) and result files (.dat, .frd).
#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "fem_calculix_deck_reader.h"
#include "sail/common/errors.h"

namespace sail::ccx {

namespace {

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> splitComma(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(trim(item));
  while (!out.empty() && out.back().empty()) out.pop_back();
  return out;
}

/// A keyword card and its data lines.
struct Card {
  std::string keyword;                        ///< upper case, without '*'
  std::map<std::string, std::string> params;  ///< upper-case names, values as written
  int line = 0;
  std::vector<std::pair<int, std::vector<std::string>>> data;  ///< (line, fields)
};

std::vector<Card> splitCards(const std::string& text, const std::string& path) {
  std::vector<Card> cards;
  std::istringstream in(text);
  std::string raw;
  int ln = 0;
  while (std::getline(in, raw)) {
    ++ln;
    const std::string l = trim(raw);
    if (l.empty() || l.rfind("**", 0) == 0) continue;
    if (l[0] == '*') {
      Card c;
      c.line = ln;
      auto f = splitComma(l.substr(1));
      if (f.empty()) throw sail::InputError(path + ":" + std::to_string(ln) + ": empty keyword");
      c.keyword = upper(f[0]);
      for (size_t k = 1; k < f.size(); ++k) {
        const auto eq = f[k].find('=');
        if (eq == std::string::npos)
          c.params[upper(f[k])] = "";
        else
          c.params[upper(trim(f[k].substr(0, eq)))] = trim(f[k].substr(eq + 1));
      }
      if (c.keyword == "INCLUDE")
        throw sail::InputError(path + ":" + std::to_string(ln) +
                               ": *INCLUDE is not supported by the importer; inline the file");
      cards.push_back(std::move(c));
    } else {
      if (cards.empty())
        throw sail::InputError(path + ":" + std::to_string(ln) + ": data line before any keyword");
      cards.back().data.emplace_back(ln, splitComma(l));
    }
  }
  return cards;
}

double toDouble(const std::string& s, const std::string& path, int line) {
  double x = 0;
  try {
    size_t pos = 0;
    x = std::stod(s, &pos);
    if (pos != s.size()) throw sail::InputError("");
  } catch (const std::exception&) {
    throw sail::InputError(path + ":" + std::to_string(line) + ": '" + s + "' is not a number");
  }
  // ccx reads nan and inf too, and then spins at 100 % CPU: refuse them here.
  if (!std::isfinite(x))
    throw sail::InputError(path + ":" + std::to_string(line) + ": '" + s +
                           "' is not a finite number");
  return x;
}

/// Largest id, count or number of a deck (ccx stores them as 32-bit integers).
constexpr double kCcxMaxInt = 2147483647.0;

int toInt(const std::string& s, const std::string& path, int line) {
  const double x = toDouble(s, path, line);
  if (x != std::floor(x))
    throw sail::InputError(path + ":" + std::to_string(line) + ": '" + s + "' is not an integer");
  if (std::abs(x) > kCcxMaxInt)
    throw sail::InputError(path + ":" + std::to_string(line) + ": '" + s +
                           "' is out of range: CalculiX's ids and counts are 32-bit integers, "
                           "valid range [-2147483647, 2147483647]");
  return static_cast<int>(x);
}

/// Members one *NSET/*ELSET, GENERATE line may produce (a deck of ten million nodes is far
/// beyond what the importer is for; the limit keeps a typo from exhausting memory).
constexpr long long kMaxGenerated = 10000000;

std::string param(const Card& c, const std::string& name, const std::string& path) {
  const auto it = c.params.find(name);
  if (it == c.params.end() || it->second.empty())
    throw sail::InputError(path + ":" + std::to_string(c.line) + ": *" + c.keyword + " needs " +
                           name + "=");
  return it->second;
}

/// Set members: numbers, or names of sets already defined; GENERATE ranges.
void readSetCard(const Card& c, std::map<std::string, std::vector<int>>& sets,
                 const std::string& name, const std::string& path) {
  std::vector<int>& s = sets[upper(name)];
  const bool gen = c.params.count("GENERATE") > 0;
  for (const auto& [ln, f] : c.data) {
    if (gen) {
      if (f.size() < 2)
        throw sail::InputError(path + ":" + std::to_string(ln) +
                               ": GENERATE needs first, last[, step]");
      const int a = toInt(f[0], path, ln), b = toInt(f[1], path, ln);
      const int inc = f.size() > 2 ? toInt(f[2], path, ln) : 1;
      if (inc <= 0)
        throw sail::InputError(path + ":" + std::to_string(ln) + ": GENERATE step must be > 0");
      const long long count = b < a ? 0 : (static_cast<long long>(b) - a) / inc + 1;
      if (count > kMaxGenerated)
        throw sail::InputError(
            path + ":" + std::to_string(ln) + ": GENERATE from " + std::to_string(a) + " to " +
            std::to_string(b) + " step " + std::to_string(inc) + " gives " + std::to_string(count) +
            " members, more than the " + std::to_string(kMaxGenerated) + " one line may generate");
      for (long long k = a; k <= b; k += inc) s.push_back(static_cast<int>(k));
      continue;
    }
    for (const std::string& x : f) {
      if (x.empty()) continue;
      if (std::isalpha(static_cast<unsigned char>(x[0]))) {
        const auto it = sets.find(upper(x));
        if (it == sets.end())
          throw sail::InputError(path + ":" + std::to_string(ln) + ": set '" + x +
                                 "' used before it is defined");
        const std::vector<int> other = it->second;
        s.insert(s.end(), other.begin(), other.end());
      } else {
        s.push_back(toInt(x, path, ln));
      }
    }
  }
}

}  // namespace

bool isMembraneType(const std::string& t) {
  return t == "M3D3" || t == "M3D4" || t == "S3" || t == "S4" || t == "S4R";
}
bool isBeamType(const std::string& t) {
  return t == "B31" || t == "B31R" || t == "B32" || t == "B32R";
}
bool isTrussType(const std::string& t) { return t == "T3D2" || t == "T3D3" || t == "T2D2"; }

namespace {

/// *INITIAL CONDITIONS, TYPE=STRESS data lines: element, integration point, six components.
void readInitialStress(const Card& c, Deck& d, const std::string& path) {
  const auto type = c.params.find("TYPE");
  if (type == c.params.end() || upper(type->second) != "STRESS" || c.params.count("USER")) return;
  for (const auto& [ln, f] : c.data) {
    if (f.size() < 8)
      throw sail::InputError(path + ":" + std::to_string(ln) +
                             ": *INITIAL CONDITIONS, "
                             "TYPE=STRESS needs element, integration point and six components");
    Vector6 v;
    for (int a = 0; a < 6; ++a) v[a] = toDouble(f[2 + a], path, ln);
    d.initial_stress[{toInt(f[0], path, ln), toInt(f[1], path, ln)}] = v;
  }
}

/// A section card (*MEMBRANE/SHELL/BEAM/SOLID SECTION, *MASS); a *SOLID SECTION without a
/// data line (3-D solids) is not needed for masses and is skipped.
void readSection(const Card& c, Deck& d, const std::string& path) {
  const std::string& k = c.keyword;
  Section s;
  s.kind = k.substr(0, k.find(' '));
  if (s.kind == "SOLID" && c.data.empty()) return;
  s.elset = upper(param(c, "ELSET", path));
  if (s.kind != "MASS") s.material = upper(param(c, "MATERIAL", path));
  if (s.kind == "BEAM") s.shape = upper(param(c, "SECTION", path));
  s.line = c.line;
  if (c.data.empty())
    throw sail::InputError(path + ":" + std::to_string(c.line) + ": *" + k + " needs a data line");
  for (const std::string& x : c.data[0].second)
    s.values.push_back(toDouble(x, path, c.data[0].first));
  d.sections.push_back(s);
}

}  // namespace

Deck parseDeck(const std::string& text, const std::string& path) {
  Deck d;
  d.path = path;
  const std::vector<Card> cards = splitCards(text, path);
  std::string material, step_procedure;
  bool in_step = false, step_perturbation = false;
  for (size_t ci = 0; ci < cards.size(); ++ci) {
    const Card& c = cards[ci];
    const std::string& k = c.keyword;
    if (k == "NODE" && !in_step) {
      for (const auto& [ln, f] : c.data) {
        if (f.size() < 3)
          throw sail::InputError(path + ":" + std::to_string(ln) +
                                 ": *NODE line needs id, x, y[, z]");
        const int id = toInt(f[0], path, ln);
        Eigen::Vector3d p(toDouble(f[1], path, ln), toDouble(f[2], path, ln),
                          f.size() > 3 ? toDouble(f[3], path, ln) : 0.0);
        d.nodes[id] = p;
        if (c.params.count("NSET")) d.nsets[upper(c.params.at("NSET"))].push_back(id);
      }
    } else if (k == "ELEMENT") {
      const std::string type = upper(param(c, "TYPE", path));
      const std::string elset = c.params.count("ELSET") ? upper(c.params.at("ELSET")) : "";
      for (const auto& [ln, f] : c.data) {
        // One line per element (enough for the element types the importer reads).
        Element e;
        e.id = toInt(f[0], path, ln);
        e.type = type;
        for (size_t a = 1; a < f.size(); ++a) e.nodes.push_back(toInt(f[a], path, ln));
        for (int n : e.nodes)
          if (!d.nodes.count(n))
            throw sail::InputError(path + ":" + std::to_string(ln) + ": element " +
                                   std::to_string(e.id) + " uses undefined node " +
                                   std::to_string(n));
        d.element_index[e.id] = d.elements.size();
        if (!elset.empty()) d.elsets[elset].push_back(e.id);
        d.elements.push_back(std::move(e));
      }
    } else if (k == "NSET") {
      readSetCard(c, d.nsets, param(c, "NSET", path), path);
    } else if (k == "ELSET") {
      readSetCard(c, d.elsets, param(c, "ELSET", path), path);
    } else if (k == "MATERIAL") {
      material = upper(param(c, "NAME", path));
    } else if (k == "DENSITY") {
      if (c.data.empty() || c.data[0].second.empty())
        throw sail::InputError(path + ":" + std::to_string(c.line) + ": *DENSITY needs a value");
      d.density[material] = toDouble(c.data[0].second[0], path, c.data[0].first);
    } else if (k == "MEMBRANE SECTION" || k == "SHELL SECTION" || k == "BEAM SECTION" ||
               k == "SOLID SECTION" || k == "MASS") {
      readSection(c, d, path);
    } else if (k == "INITIAL CONDITIONS" && !in_step) {
      readInitialStress(c, d, path);
    } else if (k == "STEP") {
      in_step = true;
      step_perturbation = c.params.count("PERTURBATION") > 0;
    } else if (k == "END STEP") {
      in_step = false;
    } else if (k == "STATIC" && in_step && d.frequency_step_line == 0) {
      d.static_step_line = c.line;
    } else if (k == "FREQUENCY" && in_step) {
      d.frequency_step_line = c.line;
      d.frequency_perturbation = step_perturbation;
      if (!c.data.empty() && !c.data[0].second.empty())
        d.frequency_count = toInt(c.data[0].second[0], path, c.data[0].first);
    }
  }
  return d;
}

namespace {

/// The whitespace-separated numbers of \p line (empty if any token is not a number).
std::vector<double> numbersOf(const std::string& line) {
  std::istringstream ls(line);
  std::vector<double> v;
  std::string tok;
  while (ls >> tok) {
    try {
      size_t pos = 0;
      v.push_back(std::stod(tok, &pos));
      if (pos != tok.size()) return {};
    } catch (const std::exception&) {
      return {};
    }
  }
  return v;
}

double maxDisplacement(const std::vector<std::map<int, Eigen::Vector3d>>& blocks) {
  double m = blocks.empty() ? -1.0 : 0.0;
  for (const auto& b : blocks)
    for (const auto& [id, u] : b) m = std::max(m, u.norm());
  return m;
}

}  // namespace

DatResults readDat(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw sail::IoError(path + ": cannot open the ccx result file");
  DatResults r;
  std::string line;
  int section = 0;  // 1 eigenvalues, 2 participation, 3 displacements, 4 stresses
  bool in_modes = false, seen_stress = false;
  while (std::getline(in, line)) {
    if (line.find("E I G E N V A L U E   O U T P U T") != std::string::npos) {
      if (!in_modes) r.static_max_displacement = maxDisplacement(r.displacements);
      in_modes = true;
      section = 1;
      r.lambda.clear();
      r.participation.clear();
      r.displacements.clear();
      continue;
    }
    if (line.find("displacements (vx,vy,vz) for set") != std::string::npos) {
      section = 3;
      r.displacements.emplace_back();
      continue;
    }
    if (line.find("stresses (elem, integ.pnt.,sxx,syy,szz,sxy,sxz,syz)") != std::string::npos) {
      section = in_modes ? 0 : 4;
      seen_stress = false;
      continue;
    }
    if (section == 4) {
      std::istringstream ls(line);
      long e = 0, p = 0;
      Vector6 v;
      if (ls >> e >> p >> v[0] >> v[1] >> v[2] >> v[3] >> v[4] >> v[5]) {
        r.static_stress[{static_cast<int>(e), static_cast<int>(p)}] = v;
        seen_stress = true;
      } else if (seen_stress) {
        section = 0;
      }
      continue;
    }
    if (section == 3) {
      std::istringstream ls(line);
      long id = 0;
      double a = 0, b = 0, c = 0;
      if (ls >> id >> a >> b >> c)
        r.displacements.back()[static_cast<int>(id)] = {a, b, c};
      else if (!r.displacements.back().empty())
        section = 0;
      continue;
    }
    if (line.find("P A R T I C I P A T I O N   F A C T O R S") != std::string::npos) {
      section = 2;
      continue;
    }
    if (line.find("E F F E C T I V E") != std::string::npos ||
        line.find("T O T A L") != std::string::npos) {
      section = 0;
      continue;
    }
    if (section == 0) continue;
    const std::vector<double> v = numbersOf(line);
    if (section == 1 && v.size() >= 4 && static_cast<int>(v[0]) == int(r.lambda.size()) + 1)
      r.lambda.push_back(v[1]);
    if (section == 2 && v.size() == 7) {
      Eigen::Matrix<double, 6, 1> p;
      for (int a = 0; a < 6; ++a) p[a] = v[1 + a];
      r.participation.push_back(p);
    }
  }
  if (!in_modes) r.static_max_displacement = maxDisplacement(r.displacements);
  if (r.lambda.empty())
    throw sail::IoError(path + ": no eigenvalue output (did the *FREQUENCY step run?)");
  return r;
}

std::vector<std::map<int, Eigen::Vector3d>> readFrdModes(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw sail::IoError(path + ": cannot open the ccx result file");
  std::vector<std::map<int, Eigen::Vector3d>> modes;
  std::string line;
  bool modal = false, in_disp = false;
  int ln = 0;
  while (std::getline(in, line)) {
    ++ln;
    if (line.rfind("  100CL", 0) == 0) {
      modal = line.find("MODAL") != std::string::npos;
      continue;
    }
    if (line.rfind(" -4  DISP", 0) == 0) {
      in_disp = modal;
      if (in_disp) modes.emplace_back();
      continue;
    }
    if (!in_disp) continue;
    if (line.rfind(" -3", 0) == 0) {
      in_disp = false;
      continue;
    }
    if (line.rfind(" -1", 0) != 0) continue;
    if (line.size() < 49)
      throw sail::IoError(path + ":" + std::to_string(ln) + ": short displacement record");
    try {
      const int id = std::stoi(line.substr(3, 10));
      modes.back()[id] =
          Eigen::Vector3d(std::stod(line.substr(13, 12)), std::stod(line.substr(25, 12)),
                          std::stod(line.substr(37, 12)));
    } catch (const std::exception&) {
      throw sail::IoError(path + ":" + std::to_string(ln) + ": unreadable displacement record");
    }
  }
  return modes;
}

}  // namespace sail::ccx
