// Readers for CalculiX input decks (a subset) and result files (.dat, .frd).
#include <algorithm>
#include <cctype>
#include <filesystem>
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

/// One data line of a card: its line number, its fields, and whether it ended with a comma
/// (an element line continued on the next one).
struct DataLine {
  int first = 0;  ///< line number
  std::vector<std::string> second;
  bool continued = false;
};

/// A keyword card and its data lines.
struct Card {
  std::string keyword;                        ///< upper case, without '*'
  std::map<std::string, std::string> params;  ///< upper-case names, values as written
  int line = 0;
  std::vector<DataLine> data;
};

/// "deck.inp:12: *NODE: ", the start of every message about a card's line.
std::string at(const std::string& path, int line, const std::string& keyword) {
  return path + ":" + std::to_string(line) + ": *" + keyword + ": ";
}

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
        throw sail::InputError(at(path, ln, "INCLUDE") +
                               "not supported by the importer; inline the file");
      cards.push_back(std::move(c));
    } else {
      if (cards.empty())
        throw sail::InputError(path + ":" + std::to_string(ln) + ": data line before any keyword");
      cards.back().data.push_back({ln, splitComma(l), l.back() == ','});
    }
  }
  return cards;
}

/// \p where: "deck.inp:12: *NODE: " (at()).
double toDouble(const std::string& s, const std::string& where) {
  double x = 0;
  try {
    size_t pos = 0;
    x = std::stod(s, &pos);
    if (pos != s.size()) throw sail::InputError("");
  } catch (const std::exception&) {
    throw sail::InputError(where + "'" + s + "' is not a number");
  }
  // ccx reads nan and inf too, and then spins at 100 % CPU: refuse them here.
  if (!std::isfinite(x)) throw sail::InputError(where + "'" + s + "' is not a finite number");
  return x;
}

/// Largest id, count or number of a deck (ccx stores them as 32-bit integers).
constexpr double kCcxMaxInt = 2147483647.0;

int toInt(const std::string& s, const std::string& where) {
  const double x = toDouble(s, where);
  if (x != std::floor(x)) throw sail::InputError(where + "'" + s + "' is not an integer");
  if (std::abs(x) > kCcxMaxInt)
    throw sail::InputError(where + "'" + s +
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
    throw sail::InputError(at(path, c.line, c.keyword) + "needs the parameter " + name + "=");
  return it->second;
}

/// Set members: numbers, or names of sets already defined; GENERATE ranges.
void readSetCard(const Card& c, std::map<std::string, std::vector<int>>& sets,
                 const std::string& name, const std::string& path) {
  std::vector<int>& s = sets[upper(name)];
  const bool gen = c.params.count("GENERATE") > 0;
  for (const auto& [ln, f, cont] : c.data) {
    const std::string where = at(path, ln, c.keyword);
    if (gen) {
      if (f.size() < 2) throw sail::InputError(where + "GENERATE needs first, last[, step]");
      const int a = toInt(f[0], where), b = toInt(f[1], where);
      const int inc = f.size() > 2 ? toInt(f[2], where) : 1;
      if (inc <= 0) throw sail::InputError(where + "GENERATE step must be > 0");
      const long long count = b < a ? 0 : (static_cast<long long>(b) - a) / inc + 1;
      if (count > kMaxGenerated)
        throw sail::InputError(where + "GENERATE from " + std::to_string(a) + " to " +
                               std::to_string(b) + " step " + std::to_string(inc) + " gives " +
                               std::to_string(count) + " members, more than the " +
                               std::to_string(kMaxGenerated) + " one line may generate");
      for (long long k = a; k <= b; k += inc) s.push_back(static_cast<int>(k));
      continue;
    }
    for (const std::string& x : f) {
      if (x.empty()) continue;
      if (std::isalpha(static_cast<unsigned char>(x[0]))) {
        const auto it = sets.find(upper(x));
        if (it == sets.end())
          throw sail::InputError(where + "set '" + x + "' used before it is defined");
        const std::vector<int> other = it->second;
        s.insert(s.end(), other.begin(), other.end());
      } else {
        s.push_back(toInt(x, where));
      }
    }
  }
}

}  // namespace

bool isMembraneType(const std::string& t) {
  return t == "M3D3" || t == "M3D4" || t == "M3D4R" || t == "M3D6" || t == "M3D8" || t == "M3D8R" ||
         t == "S3" || t == "S4" || t == "S4R" || t == "S6" || t == "S8" || t == "S8R";
}
bool isBeamType(const std::string& t) {
  return t == "B31" || t == "B31R" || t == "B32" || t == "B32R";
}
bool isTrussType(const std::string& t) { return t == "T3D2" || t == "T3D3" || t == "T2D2"; }

int nodesOfType(const std::string& t) {
  static const std::map<std::string, int> n{
      {"C3D4", 4},    {"C3D6", 6},    {"C3D8", 8},     {"C3D8R", 8},  {"C3D8I", 8},
      {"C3D10", 10},  {"C3D10T", 10}, {"C3D15", 15},   {"C3D20", 20}, {"C3D20R", 20},
      {"S3", 3},      {"S4", 4},      {"S4R", 4},      {"S6", 6},     {"S8", 8},
      {"S8R", 8},     {"M3D3", 3},    {"M3D4", 4},     {"M3D4R", 4},  {"M3D6", 6},
      {"M3D8", 8},    {"M3D8R", 8},   {"CPS3", 3},     {"CPS4", 4},   {"CPS4R", 4},
      {"CPS6", 6},    {"CPS8", 8},    {"CPS8R", 8},    {"CPE3", 3},   {"CPE4", 4},
      {"CPE4R", 4},   {"CPE6", 6},    {"CPE8", 8},     {"CPE8R", 8},  {"CAX3", 3},
      {"CAX4", 4},    {"CAX4R", 4},   {"CAX6", 6},     {"CAX8", 8},   {"CAX8R", 8},
      {"B21", 2},     {"B31", 2},     {"B31R", 2},     {"B32", 3},    {"B32R", 3},
      {"T2D2", 2},    {"T3D2", 2},    {"T3D3", 3},     {"MASS", 1},   {"SPRING1", 1},
      {"SPRING2", 2}, {"SPRINGA", 2}, {"DASHPOTA", 2}, {"GAPUNI", 2}, {"DCOUP3D", 1}};
  const auto it = n.find(t);
  return it == n.end() ? 0 : it->second;
}

namespace {

/// *INITIAL CONDITIONS, TYPE=STRESS data lines: element, integration point, six components.
void readInitialStress(const Card& c, Deck& d, const std::string& path) {
  const auto type = c.params.find("TYPE");
  if (type == c.params.end() || upper(type->second) != "STRESS" || c.params.count("USER")) return;
  for (const auto& [ln, f, cont] : c.data) {
    const std::string where = at(path, ln, c.keyword + ", TYPE=STRESS");
    if (f.size() < 8)
      throw sail::InputError(where + "a line needs element, integration point and six components");
    Vector6 v;
    for (int a = 0; a < 6; ++a) v[a] = toDouble(f[2 + a], where);
    d.initial_stress[{toInt(f[0], where), toInt(f[1], where)}] = v;
  }
}

/// A section card (*MEMBRANE/SHELL/BEAM/SOLID SECTION, *MASS) whose elements' mass the
/// importer integrates itself. Sections it cannot integrate (a *SOLID SECTION without a data
/// line: 3-D solids; a composite shell; a beam of another shape) are left to ccx's own mass
/// output (docs/calculix.md): they are not recorded here.
void readSection(const Card& c, Deck& d, const std::string& path) {
  const std::string& k = c.keyword;
  Section s;
  s.kind = k.substr(0, k.find(' '));
  if (s.kind == "SOLID" && c.data.empty()) return;
  if (s.kind == "SHELL" && c.params.count("COMPOSITE")) return;
  s.elset = upper(param(c, "ELSET", path));
  if (s.kind != "MASS") s.material = upper(param(c, "MATERIAL", path));
  if (s.kind == "BEAM") {
    s.shape = upper(param(c, "SECTION", path));
    if (s.shape != "PIPE" && s.shape != "RECT" && s.shape != "CIRC") return;
  }
  s.line = c.line;
  if (c.data.empty()) throw sail::InputError(at(path, c.line, k) + "needs a data line");
  const std::string where = at(path, c.data[0].first, k);
  for (const std::string& x : c.data[0].second) s.values.push_back(toDouble(x, where));
  const size_t need = s.kind == "BEAM" && s.shape != "CIRC" ? 2 : 1;
  if (s.values.size() < need)
    throw sail::InputError(
        where + "needs " + std::to_string(need) +
        " number(s) on its first "
        "data line (" +
        (need == 2 ? "the section's two dimensions" : "a thickness, area or mass") + ")");
  d.sections.push_back(s);
}

void readNodes(const Card& c, Deck& d, const std::string& path) {
  for (const auto& [ln, f, cont] : c.data) {
    const std::string where = at(path, ln, c.keyword);
    if (f.size() < 2) throw sail::InputError(where + "a line needs id, x[, y[, z]]");
    const int id = toInt(f[0], where);
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (size_t a = 1; a < f.size() && a < 4; ++a)
      if (!f[a].empty()) p[a - 1] = toDouble(f[a], where);
    d.nodes[id] = p;
    if (c.params.count("NSET")) d.nsets[upper(c.params.at("NSET"))].push_back(id);
  }
}

/// *ELEMENT: an element per line, continued on the next line(s) while it has fewer nodes than
/// its type needs (nodesOfType) or, for other types, while the line ends with a comma.
void readElements(const Card& c, Deck& d, const std::string& path) {
  const std::string type = upper(param(c, "TYPE", path));
  const std::string elset = c.params.count("ELSET") ? upper(c.params.at("ELSET")) : "";
  const int need = nodesOfType(type);
  for (size_t q = 0; q < c.data.size(); ++q) {
    const int ln = c.data[q].first;
    const std::string where = at(path, ln, c.keyword + ", TYPE=" + type);
    std::vector<std::string> f = c.data[q].second;
    while (q + 1 < c.data.size() &&
           (need > 0 ? static_cast<int>(f.size()) < need + 1 : c.data[q].continued)) {
      ++q;
      f.insert(f.end(), c.data[q].second.begin(), c.data[q].second.end());
    }
    f.erase(std::remove(f.begin(), f.end(), std::string()), f.end());
    Element e;
    e.id = toInt(f.at(0), where);
    e.type = type;
    for (size_t a = 1; a < f.size(); ++a) e.nodes.push_back(toInt(f[a], where));
    if (need > 0 && static_cast<int>(e.nodes.size()) != need)
      throw sail::InputError(where + "element " + std::to_string(e.id) + " has " +
                             std::to_string(e.nodes.size()) + " nodes, a " + type + " has " +
                             std::to_string(need));
    for (int n : e.nodes)
      if (!d.nodes.count(n))
        throw sail::InputError(where + "element " + std::to_string(e.id) + " uses undefined node " +
                               std::to_string(n));
    if (d.element_index.count(e.id))
      throw sail::InputError(where + "element " + std::to_string(e.id) + " is defined twice");
    d.element_index[e.id] = d.elements.size();
    if (!elset.empty()) d.elsets[elset].push_back(e.id);
    d.elements.push_back(std::move(e));
  }
}

/// The step cards: *STEP, *STATIC, *FREQUENCY, *END STEP (lines kept for the run copy).
void readStepCard(const Card& c, Deck& d, bool& in_step, bool& perturbation,
                  const std::string& path) {
  const std::string& k = c.keyword;
  if (k == "STEP") {
    if (in_step)
      throw sail::InputError(at(path, c.line, k) +
                             "a *STEP inside a step (the step before "
                             "lacks its *END STEP)");
    in_step = true;
    perturbation = c.params.count("PERTURBATION") > 0;
    if (d.first_step_line == 0) d.first_step_line = c.line;
    d.step_lines.push_back(c.line);
    d.step_end_lines.push_back(0);
    d.step_procedures.emplace_back();
  } else if (k == "END STEP") {
    if (!in_step) throw sail::InputError(at(path, c.line, k) + "no *STEP before it");
    in_step = false;
    d.step_end_lines.back() = c.line;
  } else if (!in_step) {
    throw sail::InputError(at(path, c.line, k) + "a step procedure outside a *STEP");
  } else {
    d.step_procedures.back() = k;
    const int step = static_cast<int>(d.step_lines.size()) - 1;
    if (k == "STATIC" && d.frequency_step_line == 0) {
      d.static_step_line = c.line;
      d.static_step = step;
    } else if (k == "FREQUENCY") {
      d.frequency_step_line = c.line;
      d.frequency_step = step;
      d.frequency_perturbation = perturbation;
      if (!c.data.empty() && !c.data[0].second.empty())
        d.frequency_count = toInt(c.data[0].second[0], at(path, c.data[0].first, k));
    }
  }
}

}  // namespace

namespace {

void expandInto(const std::string& text, const std::string& path, int depth, std::string& out,
                std::vector<LineOrigin>& origin) {
  std::istringstream in(text);
  std::string raw;
  for (int ln = 1; std::getline(in, raw); ++ln) {
    const std::string l = trim(raw);
    const bool card = !l.empty() && l[0] == '*' && l.rfind("**", 0) != 0;
    const std::vector<std::string> f = card ? splitComma(l.substr(1)) : std::vector<std::string>{};
    if (f.empty() || upper(f[0]) != "INCLUDE") {
      out += raw + "\n";
      origin.push_back({path, ln});
      continue;
    }
    const std::string where = at(path, ln, "INCLUDE");
    std::string file;
    for (size_t k = 1; k < f.size(); ++k) {
      const auto eq = f[k].find('=');
      if (eq != std::string::npos && upper(trim(f[k].substr(0, eq))) == "INPUT")
        file = trim(f[k].substr(eq + 1));
    }
    if (file.size() >= 2 && file.front() == '"' && file.back() == '"')
      file = file.substr(1, file.size() - 2);
    if (file.empty()) throw sail::InputError(where + "needs the parameter INPUT=<file>");
    if (depth >= 10)
      throw sail::InputError(
          where + "'" + file +
          "': more than 10 nested *INCLUDE levels (does a file include itself?)");
    const std::filesystem::path p = std::filesystem::path(file).is_absolute()
                                        ? std::filesystem::path(file)
                                        : std::filesystem::path(path).parent_path() / file;
    std::ifstream f_in(p);
    if (!f_in)
      throw sail::InputError(where + "cannot open '" + file + "' (looked for " + p.string() +
                             ", relative to the including file's folder)");
    std::stringstream ss;
    ss << f_in.rdbuf();
    expandInto(ss.str(), p.string(), depth + 1, out, origin);
  }
}

}  // namespace

std::string expandIncludes(const std::string& text, const std::string& path,
                           std::vector<LineOrigin>& origin) {
  std::string out;
  origin.clear();
  expandInto(text, path, 0, out, origin);
  return out;
}

std::string relocateMessage(const std::string& message, const std::string& path,
                            const std::vector<LineOrigin>& origin) {
  const std::string head = path + ":";
  if (message.rfind(head, 0) != 0) return message;
  size_t e = head.size();
  while (e < message.size() && std::isdigit(static_cast<unsigned char>(message[e]))) ++e;
  if (e == head.size() || e >= message.size() || message[e] != ':') return message;
  const size_t ln = std::stoul(message.substr(head.size(), e - head.size()));
  if (ln < 1 || ln > origin.size()) return message;
  const LineOrigin& o = origin[ln - 1];
  return o.file + ":" + std::to_string(o.line) + message.substr(e);
}

Deck parseDeck(const std::string& text, const std::string& path) {
  Deck d;
  d.path = path;
  const std::vector<Card> cards = splitCards(text, path);
  std::string material;
  bool in_step = false, step_perturbation = false;
  for (const Card& c : cards) {
    const std::string& k = c.keyword;
    if (k == "NODE" && !in_step) {
      readNodes(c, d, path);
    } else if (k == "ELEMENT") {
      readElements(c, d, path);
    } else if (k == "NSET") {
      readSetCard(c, d.nsets, param(c, "NSET", path), path);
    } else if (k == "ELSET") {
      readSetCard(c, d.elsets, param(c, "ELSET", path), path);
    } else if (k == "MATERIAL") {
      material = upper(param(c, "NAME", path));
    } else if (k == "DENSITY") {
      if (c.data.empty() || c.data[0].second.empty())
        throw sail::InputError(at(path, c.line, k) + "needs a value");
      d.density[material] = toDouble(c.data[0].second[0], at(path, c.data[0].first, k));
    } else if (k == "MEMBRANE SECTION" || k == "SHELL SECTION" || k == "BEAM SECTION" ||
               k == "SOLID SECTION" || k == "MASS") {
      readSection(c, d, path);
    } else if (k == "INITIAL CONDITIONS" && !in_step) {
      readInitialStress(c, d, path);
    } else if (k == "STEP" || k == "END STEP" || k == "STATIC" || k == "FREQUENCY") {
      readStepCard(c, d, in_step, step_perturbation, path);
    }
  }
  if (in_step)
    throw sail::InputError(path + ":" + std::to_string(d.step_lines.back()) +
                           ": *STEP: the last step has no *END STEP");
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

/// What the lines after a header of the .dat hold.
enum class DatBlock {
  None,
  Eigenvalues,
  Participation,
  Displacements,
  Stresses,
  TotalMass,
  TotalSecondMoment,
  CenterOfGravity
};

/// The block a " ... for set NAME and time T" header starts, and its set name (upper case).
DatBlock headerBlock(const std::string& line, std::string& set) {
  const auto f = line.find(" for set ");
  if (f == std::string::npos) return DatBlock::None;
  const auto e = line.find(" and time", f);
  set = upper(trim(line.substr(f + 9, e == std::string::npos ? std::string::npos : e - f - 9)));
  const std::string head = trim(line.substr(0, f));
  if (head.rfind("displacements (vx,vy,vz)", 0) == 0) return DatBlock::Displacements;
  if (head.rfind("stresses (elem, integ.pnt.", 0) == 0) return DatBlock::Stresses;
  if (head == "total mass") return DatBlock::TotalMass;
  if (head.rfind("total mass moment of inertia (", 0) == 0) return DatBlock::TotalSecondMoment;
  if (head == "center of gravity") return DatBlock::CenterOfGravity;
  return DatBlock::None;
}

/// One data line of a block (blank lines are skipped by the caller).
void readDatLine(DatBlock b, const std::vector<double>& v, bool in_modes, int mode,
                 const std::string& set, const std::string& mass_set, DatResults& r) {
  if (b == DatBlock::Eigenvalues && v.size() >= 4 &&
      static_cast<int>(v[0]) == int(r.lambda.size()) + 1) {
    r.lambda.push_back(v[1]);
  } else if (b == DatBlock::Participation && v.size() == 7) {
    r.participation.push_back(Eigen::Map<const Vector6>(v.data() + 1));
  } else if (b == DatBlock::Displacements && v.size() == 4) {
    const Eigen::Vector3d u(v[1], v[2], v[3]);
    if (!in_modes) {
      r.static_max_displacement = std::max(r.static_max_displacement, u.norm());
    } else if (mode >= 1) {
      if (static_cast<int>(r.displacements.size()) < mode) r.displacements.resize(mode);
      r.displacements[mode - 1][static_cast<int>(v[0])] = u;
    }
  } else if (b == DatBlock::Stresses && !in_modes && v.size() == 8) {
    r.static_stress[{static_cast<int>(v[0]), static_cast<int>(v[1])}] =
        Eigen::Map<const Vector6>(v.data() + 2);
  } else if (in_modes && mode == 1 && set == mass_set && !mass_set.empty()) {
    if (b == DatBlock::TotalMass && v.size() == 1) {
      r.set_mass.m = v[0];
      r.set_mass.present = true;
    } else if (b == DatBlock::TotalSecondMoment && v.size() == 6) {
      r.set_mass.P << v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2];
    } else if (b == DatBlock::CenterOfGravity && v.size() == 3) {
      r.set_mass.cg = Eigen::Vector3d(v[0], v[1], v[2]);
    }
  }
}

}  // namespace

DatResults readDat(const std::string& path, const std::string& mass_set) {
  std::ifstream in(path);
  if (!in) throw sail::IoError(path + ": cannot open the ccx result file");
  DatResults r;
  std::string line, set;
  DatBlock block = DatBlock::None;
  bool in_modes = false;
  int mode = 0;
  const std::string want = upper(mass_set);
  while (std::getline(in, line)) {
    if (line.find("E I G E N V A L U E   O U T P U T") != std::string::npos) {
      in_modes = true;
      block = DatBlock::Eigenvalues;
      mode = 0;
      r.lambda.clear();
      r.participation.clear();
      r.displacements.clear();
      r.set_mass = {};
    } else if (line.find("E I G E N V A L U E    N U M B E R") != std::string::npos) {
      const std::vector<double> v = numbersOf(line.substr(line.rfind('R') + 1));
      mode = v.size() == 1 ? static_cast<int>(v[0]) : 0;
      block = DatBlock::None;
    } else if (line.find("P A R T I C I P A T I O N   F A C T O R S") != std::string::npos) {
      block = DatBlock::Participation;
    } else if (line.find("E F F E C T I V E") != std::string::npos ||
               line.find("T O T A L") != std::string::npos) {
      block = DatBlock::None;
    } else if (line.find(" for set ") != std::string::npos) {
      block = headerBlock(line, set);
    } else if (block != DatBlock::None && !trim(line).empty()) {
      const std::vector<double> v = numbersOf(line);
      if (v.empty()) continue;  // column titles
      readDatLine(block, v, in_modes, mode, set, want, r);
    }
  }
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
