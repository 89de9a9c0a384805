// CalculiX results -> ModalModel contract (docs/calculix.md).
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "fem_calculix_deck_reader.h"
#include "sail/common/child_process.h"
#include "sail/common/errors.h"
#include "sail/common/files.h"
#include "sail/fem_export/fem_calculix.h"
#include "sail/fem_export/fem_modal.h"
#include "sail/geometry/constants.h"
#include "sail/geometry/frames.h"
#include "utc_time.h"

#ifndef SAIL_VERSION
#define SAIL_VERSION "unknown"
#endif

namespace sail {

namespace fs = std::filesystem;

/// The parent of the private run folders: \p given, else the working directory when the
/// folder is kept (so that it is found), else $TMPDIR or /tmp. Created if missing; an
/// IoError naming the folder if it cannot be created or written.
std::string calculixScratchParent(const std::string& given, bool keep) {
  std::string parent = given;
  if (parent.empty() && keep) parent = fs::current_path().string();
  if (parent.empty()) parent = std::getenv("TMPDIR") ? std::getenv("TMPDIR") : "/tmp";
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw sail::IoError("scratch folder '" + parent + "' cannot be created: " + ec.message());
  if (!fs::is_directory(parent))
    throw sail::IoError("scratch folder '" + parent + "' is not a folder");
  if (access(parent.c_str(), W_OK | X_OK) != 0)
    throw sail::IoError("scratch folder '" + parent + "' is not writable: " + std::strerror(errno));
  return parent;
}

namespace {

std::string tailOf(const std::string& path, int lines) {
  std::ifstream in(path);
  std::vector<std::string> all;
  std::string l;
  while (std::getline(in, l)) all.push_back(l);
  std::string out;
  for (size_t k = all.size() > size_t(lines) ? all.size() - lines : 0; k < all.size(); ++k)
    out += "  | " + all[k] + "\n";
  return out;
}

/// The signal (SIGINT, SIGTERM, SIGHUP) that arrived while ccx ran, 0 if none.
volatile std::sig_atomic_t g_ccx_signal = 0;
extern "C" void onSignalDuringCcx(int sig) { g_ccx_signal = sig; }

/// Installs onSignalDuringCcx for the signals that end a run and restores the previous
/// handlers when it goes out of scope.
class CcxSignalGuard {
 public:
  CcxSignalGuard() {
    g_ccx_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = onSignalDuringCcx;
    sigemptyset(&sa.sa_mask);
    for (size_t k = 0; k < kSignals.size(); ++k) sigaction(kSignals[k], &sa, &old_[k]);
  }
  ~CcxSignalGuard() {
    for (size_t k = 0; k < kSignals.size(); ++k) sigaction(kSignals[k], &old_[k], nullptr);
  }
  CcxSignalGuard(const CcxSignalGuard&) = delete;
  CcxSignalGuard& operator=(const CcxSignalGuard&) = delete;

 private:
  static constexpr std::array<int, 3> kSignals{SIGINT, SIGTERM, SIGHUP};
  std::array<struct sigaction, 3> old_{};
};

/// Starts ccx in \p dir (no shell: argv), its output in ccx.log; it dies with this process.
pid_t startCcx(const std::string& dir, const CalculixImportOptions& o) {
  ProcessOptions p;
  p.workingDirectory = dir;
  p.outputFile = dir + "/ccx.log";
  p.deathSignal = SIGKILL;
  p.environment = {"OMP_NUM_THREADS=1", "CCX_NPROC_EQUATION_SOLVER=1"};
  try {
    return startProcess({o.ccx, "-i", "job"}, p);
  } catch (const IoError& e) {
    throw IoError(std::string(e.what()) +
                  " (not installed? Debian package calculix-ccx); "
                  "run folder kept: " +
                  dir);
  }
}

/// Waits for ccx; on a signal or past the time limit stops it (SIGTERM, then SIGKILL),
/// removes \p dir and throws (a signal is raised again once the folder is gone).
int waitForCcx(pid_t pid, const std::string& dir, const CalculixImportOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  int status = 0;
  for (;;) {
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid || (r < 0 && errno != EINTR)) return status;
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const int sig = g_ccx_signal;
    if (sig != 0 || t > o.ccx_time_limit) {
      kill(pid, SIGTERM);
      for (int k = 0; k < 40 && waitpid(pid, &status, WNOHANG) == 0; ++k)
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      std::error_code ec;
      fs::remove_all(dir, ec);
      if (sig != 0) {
        signal(sig, SIG_DFL);
        raise(sig);
      }
      throw sail::IoError("ccx ran longer than its time limit of " +
                          formatNumber(o.ccx_time_limit) + " s and was stopped (run folder " + dir +
                          " removed); a deck with non-finite or huge numbers can make ccx "
                          "spin, otherwise raise the limit");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

/// A fresh private folder "<parent>/<prefix>XXXXXX".
std::string makeRunFolder(const std::string& parent, const std::string& prefix) {
  std::string templ = (fs::path(parent) / (prefix + "XXXXXX")).string();
  std::vector<char> buf(templ.begin(), templ.end());
  buf.push_back('\0');
  if (!mkdtemp(buf.data()))
    throw sail::IoError("scratch folder '" + parent +
                        "': cannot create a run folder in it: " + std::strerror(errno));
  return buf.data();
}

/// Runs ccx on \p run_text (the deck with the importer's output requests) in a fresh private
/// folder; returns the result base path.
std::string runCcx(const std::string& run_text, const std::string& deck_path,
                   const CalculixImportOptions& o, CalculixImportReport& rep) {
  const std::string dir =
      makeRunFolder(calculixScratchParent(o.scratch_parent, o.keep_scratch), "sail_ccx_");
  rep.run_dir = dir;
  writeFileAtomically(dir + "/job.inp", run_text, "the ccx input");
  const auto t0 = std::chrono::steady_clock::now();
  int status = 0;
  {
    const CcxSignalGuard guard;
    status = waitForCcx(startCcx(dir, o), dir, o);
  }
  rep.ccx_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string log = dir + "/ccx.log";
  const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0 &&
                  readText(log).find("Job finished") != std::string::npos;
  if (!ok) {
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    throw sail::IoError(
        (code == 127 ? "cannot run '" + o.ccx + "' (not installed? Debian package calculix-ccx)"
                     : "ccx failed on " + deck_path + " (exit " + std::to_string(code) + ")") +
        "; run folder kept: " + dir +
        " (job.inp is the deck with the importer's output "
        "requests); end of " +
        log + ":\n" + tailOf(log, 15));
  }
  return dir + "/job";
}

/// A set name not used by the deck: \p base, else base_2, base_3, ...
std::string freeSetName(const std::map<std::string, std::vector<int>>& sets,
                        const std::string& base) {
  std::string name = base;
  for (int k = 2; sets.count(name); ++k) name = base + "_" + std::to_string(k);
  return name;
}

/// A *NSET/*ELSET card listing \p ids, 8 per line.
std::string setCard(const std::string& keyword, const std::string& name,
                    const std::vector<int>& ids) {
  std::ostringstream os;
  os << "*" << keyword << ", " << keyword << "=" << name << "\n";
  for (size_t k = 0; k < ids.size(); ++k)
    os << ids[k] << (k + 1 == ids.size() || k % 8 == 7 ? "\n" : ", ");
  return os.str();
}

/// Names of the sets the run copy adds.
struct RunSets {
  std::string nodes, other, prestressed;
};

/// The private copy that ccx runs: the deck as written (cards the importer does not read
/// pass through unchanged) plus, marked by comment lines, the output the importer reads
/// (docs/calculix.md, "What fem_import adds to its copy"): before the first *STEP a node set
/// of every node and element sets of the elements whose mass ccx gives and of those with
/// initial stresses; in the *FREQUENCY step *NODE PRINT U at every node (in global axes) and
/// the EMAS totals; in the *STATIC step before it (decks with initial stresses) U and S.
std::string runCopy(const std::string& text, const ccx::Deck& d, const std::vector<int>& other,
                    RunSets& sets) {
  const std::string mark = "** added by fem_import (docs/calculix.md)\n";
  std::vector<int> all, pre;
  for (const auto& [id, p] : d.nodes) all.push_back(id);
  for (const auto& [key, s0] : d.initial_stress)
    if (pre.empty() || pre.back() != key.first) pre.push_back(key.first);
  pre.erase(std::unique(pre.begin(), pre.end()), pre.end());
  sets.nodes = freeSetName(d.nsets, "SAILIMPORT_NODES");
  sets.other = other.empty() ? "" : freeSetName(d.elsets, "SAILIMPORT_MASS");
  const bool check_static = d.static_step >= 0 && !pre.empty();
  sets.prestressed = check_static ? freeSetName(d.elsets, "SAILIMPORT_PRESTRESSED") : "";
  std::map<int, std::string> before;  // line -> text inserted before it
  std::string model = mark + setCard("NSET", sets.nodes, all);
  if (!other.empty()) model += setCard("ELSET", sets.other, other);
  if (check_static) model += setCard("ELSET", sets.prestressed, pre);
  before[d.first_step_line] += model;
  std::string freq = mark + "*NODE PRINT, NSET=" + sets.nodes + ", GLOBAL=YES\nU\n";
  if (!other.empty()) freq += "*EL PRINT, ELSET=" + sets.other + ", TOTALS=ONLY\nEMAS\n";
  before[d.step_end_lines.at(d.frequency_step)] += freq;
  if (check_static)
    before[d.step_end_lines.at(d.static_step)] +=
        mark + "*NODE PRINT, NSET=" + sets.nodes +
        ", GLOBAL=YES\nU\n*EL PRINT, ELSET=" + sets.prestressed + "\nS\n";
  std::istringstream in(text);
  std::ostringstream out;
  std::string line;
  for (int ln = 1; std::getline(in, line); ++ln) {
    const auto it = before.find(ln);
    if (it != before.end()) out << it->second;
    out << line << "\n";
  }
  return out.str();
}

/// Mass, first moment and second moment integral(p p^T dm) about the deck origin, from the
/// element definitions (exact integrals of uniform triangles, lines and points).
struct ElementMass {
  double m = 0;
  Eigen::Vector3d S = Eigen::Vector3d::Zero();
  Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
  std::vector<std::string> skipped;  ///< types of the elements in other_ids
  std::vector<int> other_ids;        ///< elements not integrated here (ccx's EMAS has them)
};

/// Element types without mass (ccx gives them none either).
bool isMasslessType(const std::string& t) {
  return t.rfind("SPRING", 0) == 0 || t.rfind("DASHPOT", 0) == 0 || t.rfind("GAP", 0) == 0 ||
         t == "DCOUP3D";
}

void addTriangle(ElementMass& em, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                 const Eigen::Vector3d& c, double mu) {
  const double A = 0.5 * (b - a).cross(c - a).norm();
  const double m = mu * A;
  const Eigen::Vector3d s = a + b + c;
  em.m += m;
  em.S += m * s / 3.0;
  em.P +=
      m / 12.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
}

ElementMass calcElementMass(const ccx::Deck& d) {
  ElementMass em;
  std::map<int, double> elem_density;  // mass per area, per length, or mass
  std::map<int, std::string> elem_kind;
  for (const ccx::Section& s : d.sections) {
    const auto it = d.elsets.find(s.elset);
    const std::string card = d.path + ":" + std::to_string(s.line) + ": *" +
                             (s.kind == "MASS" ? "MASS" : s.kind + " SECTION") + ": ";
    if (it == d.elsets.end())
      throw sail::InputError(card + "element set '" + s.elset + "' is not defined");
    double rho = 0;
    if (s.kind != "MASS") {
      if (!d.density.count(s.material))
        throw sail::InputError(card + "material '" + s.material + "' has no *DENSITY");
      rho = d.density.at(s.material);
    }
    double w = 0;
    const auto& v = s.values;
    if (s.kind == "MASS")
      w = v.at(0);
    else if (s.kind == "MEMBRANE" || s.kind == "SHELL")
      w = rho * v.at(0);
    else if (s.kind == "SOLID")
      w = rho * v.at(0);  // trusses: mass per length rho A
    else if (s.shape == "PIPE")
      w = rho * sail::kPi * (v.at(0) * v.at(0) - std::pow(v.at(0) - v.at(1), 2));
    else if (s.shape == "RECT")
      w = rho * v.at(0) * v.at(1);
    else if (s.shape == "CIRC")
      w = rho * sail::kPi * v.at(0) * v.at(0);
    for (int e : it->second) {
      elem_density[e] = w;
      elem_kind[e] = s.kind;
    }
  }
  for (const ccx::Element& e : d.elements) {
    const auto it = elem_density.find(e.id);
    auto P = [&](int k) { return d.nodes.at(e.nodes[k]); };
    if (isMasslessType(e.type)) continue;
    if (it == elem_density.end()) {
      em.skipped.push_back(e.type);
      em.other_ids.push_back(e.id);
      continue;
    }
    const double w = it->second;
    if (e.type == "MASS") {
      const Eigen::Vector3d p = P(0);
      em.m += w;
      em.S += w * p;
      em.P += w * p * p.transpose();
    } else if (ccx::isMembraneType(e.type) && elem_kind[e.id] != "SOLID") {
      addTriangle(em, P(0), P(1), P(2), w);
      if (ccx::cornersOf(e.type) == 4) addTriangle(em, P(0), P(2), P(3), w);
    } else if (ccx::isBeamType(e.type) ||
               (ccx::isTrussType(e.type) && elem_kind[e.id] == "SOLID")) {
      const Eigen::Vector3d a = P(0), b = P(e.nodes.size() - 1), dd = b - a;
      const double m = w * dd.norm();
      em.m += m;
      em.S += m * (a + 0.5 * dd);
      em.P += m * (a * a.transpose() + 0.5 * (a * dd.transpose() + dd * a.transpose()) +
                   dd * dd.transpose() / 3.0);
    } else {
      em.skipped.push_back(e.type);
      em.other_ids.push_back(e.id);
    }
  }
  return em;
}

Eigen::Matrix3d inertiaAbout(const Eigen::Matrix3d& P, double m, const Eigen::Vector3d& S,
                             const Eigen::Vector3d& c) {
  // J_c = trace(P_c) I - P_c with P_c = P - S c^T - c S^T + m c c^T.
  const Eigen::Matrix3d Pc = P - S * c.transpose() - c * S.transpose() + m * c * c.transpose();
  return Pc.trace() * Eigen::Matrix3d::Identity() - Pc;
}

const std::vector<int>& requireSet(const ccx::Deck& d, const std::string& name) {
  const auto it = d.nsets.find(name);
  if (it == d.nsets.end() || it->second.empty())
    throw sail::InputError(d.path + ": node set '" + name +
                           "' is missing or empty (the importer needs HUB and TIP1..TIP4)");
  for (int n : it->second)
    if (!d.nodes.count(n))
      throw sail::InputError(d.path + ": node set '" + name + "' names undefined node " +
                             std::to_string(n));
  return it->second;
}

/// Everything read from the run, with the rigid modes separated.
struct Results {
  std::vector<double> lambda;  ///< SI, elastic
  std::vector<int> elastic;    ///< mode indices (0-based) of the elastic modes kept
  std::vector<int> rigid;
  ccx::DatResults dat;
  std::vector<std::map<int, Eigen::Vector3d>> frd;
};

/// The mode shapes at every deck node: the .dat's *NODE PRINT U (7 digits, at the deck's own
/// nodes even where ccx expands beams and membranes; the importer's run copy prints them),
/// else, for a run made elsewhere (--results), the .frd (6 digits).
std::vector<std::map<int, Eigen::Vector3d>> modeShapes(const std::string& base, const ccx::Deck& d,
                                                       const ccx::DatResults& dat, bool own_run) {
  const size_t nm = dat.lambda.size();
  auto covers = [&](const std::vector<std::map<int, Eigen::Vector3d>>& u) {
    if (u.size() != nm) return false;
    for (const auto& m : u)
      for (const auto& [id, p] : d.nodes)
        if (!m.count(id)) return false;
    return true;
  };
  if (covers(dat.displacements)) return dat.displacements;
  const std::string how =
      own_run ? "the importer's *NODE PRINT in its run copy did not print them (a bug: please "
                "report it with the deck)"
              : "a run made elsewhere (--results) must print U at every node in its *FREQUENCY "
                "step: *NODE PRINT, NSET=<all nodes> / U (or *NODE FILE / U for the .frd); "
                "without --results fem_import adds that output itself";
  if (own_run || !fs::exists(base + ".frd"))
    throw sail::IoError(base + ".dat: no displacements of every deck node in every mode (" + how +
                        ")");
  std::vector<std::map<int, Eigen::Vector3d>> frd = ccx::readFrdModes(base + ".frd");
  if (frd.size() != nm)
    throw sail::IoError(base + ".frd: " + std::to_string(frd.size()) +
                        " modal displacement blocks, but " + base + ".dat has " +
                        std::to_string(nm) + " eigenvalues (" + how + ")");
  for (size_t k = 0; k < nm; ++k)
    for (const auto& [id, p] : d.nodes)
      if (!frd[k].count(id))
        throw sail::IoError(base + ".frd: node " + std::to_string(id) +
                            " has no displacement in mode " + std::to_string(k + 1) + " (" + how +
                            ")");
  return frd;
}

Results readResults(const std::string& base, const ccx::Deck& d, const CalculixImportOptions& o,
                    const RunSets& sets, CalculixImportReport& rep) {
  Results r;
  r.dat = ccx::readDat(base + ".dat", sets.other);
  const int nm = static_cast<int>(r.dat.lambda.size());
  rep.computed_modes = nm;
  r.frd = modeShapes(base, d, r.dat, !sets.nodes.empty());
  // Rigid modes: the r lowest (r <= 6) when they sit a factor 1/rigid_tol below the next one.
  std::vector<int> order(nm);
  for (int k = 0; k < nm; ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return std::abs(r.dat.lambda[a]) < std::abs(r.dat.lambda[b]);
  });
  int nr = 0;
  for (int q = 1; q <= std::min(6, nm - 1); ++q)
    if (std::abs(r.dat.lambda[order[q - 1]]) <= o.rigid_tol * std::abs(r.dat.lambda[order[q]]))
      nr = q;
  std::vector<bool> is_rigid(nm, false);
  for (int q = 0; q < nr; ++q) is_rigid[order[q]] = true;
  const double T2 = o.time_unit * o.time_unit;
  for (int k = 0; k < nm; ++k) {
    const double l = r.dat.lambda[k];
    if (is_rigid[k]) {
      r.rigid.push_back(k);
    } else if (l <= 0) {
      throw sail::NumericalError(base + ".dat: mode " + std::to_string(k + 1) +
                                 " has a negative eigenvalue " + sail::formatNumber(l) +
                                 " that is not a rigid mode (unstable pre-stress or numerical "
                                 "trouble)");
    } else if (o.modes == 0 || static_cast<int>(r.elastic.size()) < o.modes) {
      r.elastic.push_back(k);
      r.lambda.push_back(l / T2);
    }
  }
  if (r.rigid.size() > 6)
    throw sail::NumericalError(base + ".dat: " + std::to_string(r.rigid.size()) +
                               " near-zero eigenvalues (more than 6 rigid modes: a mechanism?)");
  if (o.modes > 0 && static_cast<int>(r.elastic.size()) < o.modes)
    throw sail::NumericalError(base + ".dat: only " + std::to_string(r.elastic.size()) +
                               " elastic modes computed, " + std::to_string(o.modes) +
                               " requested (raise the *FREQUENCY count on line " +
                               std::to_string(d.frequency_step_line) + ")");
  rep.rigid_modes = static_cast<int>(r.rigid.size());
  rep.rigid_lambda.resize(r.rigid.size());
  for (size_t k = 0; k < r.rigid.size(); ++k) rep.rigid_lambda[k] = r.dat.lambda[r.rigid[k]] / T2;
  return r;
}

/// The static step against the deck's initial stresses (docs/calculix.md): every printed
/// point that has one; a warning when the largest relative change exceeds 1e-5.
void checkPrestress(const ccx::Deck& d, const ccx::DatResults& dat, CalculixImportReport& rep) {
  rep.static_max_displacement = dat.static_max_displacement;
  for (const auto& [key, s0] : d.initial_stress) {
    const auto it = dat.static_stress.find(key);
    if (it == dat.static_stress.end() || !(s0.norm() > 0)) continue;
    ++rep.prestress_points;
    rep.prestress_change = std::max(rep.prestress_change, (it->second - s0).norm() / s0.norm());
  }
  if (rep.prestress_points > 0 && rep.prestress_change > 1e-5)
    rep.warnings.push_back("the static step changed the initial stresses by up to " +
                           sail::formatNumber(rep.prestress_change) +
                           " (relative): the deck's pre-stress is not in equilibrium");
}

/// Mass, CM and inertia about the CM; fills the report's two estimates.
/// Adds ccx's mass of the elements the importer does not integrate (EMAS totals of the run
/// copy's set) to \p em, or warns that their mass is missing from the element sum.
void addCcxSetMass(ElementMass& em, const ccx::DatResults& dat, CalculixImportReport& rep) {
  if (em.other_ids.empty()) return;
  std::set<std::string> types(em.skipped.begin(), em.skipped.end());
  std::string list;
  for (const std::string& t : types) list += (list.empty() ? "" : ", ") + t;
  if (!dat.set_mass.present) {
    rep.warnings.push_back("element type(s) " + list + " (" + std::to_string(em.other_ids.size()) +
                           " elements) have no mass in the element-mass sum (a run made "
                           "elsewhere: ccx's EMAS output of them is not in the .dat)");
    return;
  }
  const ccx::SetMass& sm = dat.set_mass;
  em.m += sm.m;
  em.S += sm.m * sm.cg;
  em.P += sm.P;
  rep.mass_ccx_other = sm.m;
  rep.ccx_mass_types = list;
}

void calcMassProperties(const ccx::Deck& d, const Results& r, const CalculixImportOptions& o,
                        ElementMass em, CalculixImportReport& rep, double& m, Eigen::Vector3d& cm,
                        Eigen::Matrix3d& J) {
  addCcxSetMass(em, r.dat, rep);
  rep.mass_elements = em.m;
  if (em.m > 0) rep.inertia_elements = inertiaAbout(em.P, em.m, em.S, em.S / em.m);
  const bool have_matrix = r.rigid.size() == 6 && r.dat.participation.size() == r.dat.lambda.size();
  Eigen::Matrix<double, 6, 6> G = Eigen::Matrix<double, 6, 6>::Zero();
  if (have_matrix) {
    for (int k : r.rigid) G += r.dat.participation[k] * r.dat.participation[k].transpose();
    rep.mass_matrix = G.topLeftCorner<3, 3>().trace() / 3;
    const Eigen::Vector3d S(-G(2, 4), G(2, 3), G(0, 4));
    const Eigen::Vector3d c = S / rep.mass_matrix;
    const Eigen::Matrix3d JO = G.bottomRightCorner<3, 3>();
    rep.inertia_matrix =
        JO - rep.mass_matrix * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
    for (int e : r.elastic)
      for (int j = 0; j < 6; ++j)
        rep.max_rigid_coupling = std::max(rep.max_rigid_coupling,
                                          std::abs(r.dat.participation[e][j]) / std::sqrt(G(j, j)));
  }
  MassSource src = o.mass_source;
  if (src == MassSource::Auto) src = have_matrix ? MassSource::Matrix : MassSource::Elements;
  if (src == MassSource::Matrix && !have_matrix)
    throw sail::NumericalError(d.path +
                               ": mass source 'matrix' needs 6 rigid modes and the "
                               "participation factors in the .dat (found " +
                               std::to_string(r.rigid.size()) + " rigid modes)");
  if (src == MassSource::Matrix) {
    rep.mass_source = "ccx mass matrix (participation factors of the 6 rigid modes)";
    m = rep.mass_matrix;
    cm = Eigen::Vector3d(-G(2, 4), G(2, 3), G(0, 4)) / m;
    J = rep.inertia_matrix;
  } else {
    rep.mass_source = "element masses (exact integrals over the deck's elements)";
    if (!(em.m > 0)) throw sail::InputError(d.path + ": the elements carry no mass");
    m = em.m;
    cm = em.S / em.m;
    J = rep.inertia_elements;
  }
  double size = 0;
  for (const auto& [id, p] : d.nodes) size = std::max(size, p.norm());
  for (int c = 0; c < 3; ++c)
    if (std::abs(cm[c]) < 1e-9 * size) cm[c] = 0.0;  // round-off of symmetric decks
  J = 0.5 * (J + J.transpose()).eval();
}

/// Hub rotation per mode from a least-squares rigid fit to the HUB set's displacements.
bool hubRotation(const ccx::Deck& d, const std::vector<int>& hub,
                 const std::map<int, Eigen::Vector3d>& u, Eigen::Vector3d& theta) {
  if (hub.size() < 3) return false;
  const Eigen::Vector3d p0 = d.nodes.at(hub[0]);
  Eigen::MatrixXd A(3 * hub.size(), 6);
  Eigen::VectorXd b(3 * hub.size());
  for (size_t i = 0; i < hub.size(); ++i) {
    const Eigen::Vector3d r = d.nodes.at(hub[i]) - p0;
    Eigen::Matrix3d rx;
    rx << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
    A.block<3, 3>(3 * i, 0).setIdentity();
    A.block<3, 3>(3 * i, 3) = -rx;  // theta x r = -r x theta
    b.segment<3>(3 * i) = u.at(hub[i]);
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  if (qr.rank() < 6) return false;
  theta = qr.solve(b).tail<3>();
  return true;
}

}  // namespace

namespace {

void fillMesh(const ccx::Deck& d, const Results& r, const std::map<int, int>& index,
              const Eigen::Vector3d& cm, const CalculixImportOptions& o, ModalModelData& md,
              std::vector<std::array<int, 3>>& tri) {
  const int N = static_cast<int>(r.elastic.size());
  const int nn = static_cast<int>(d.nodes.size());
  md.nodes.resize(nn, 3);
  md.Phi_nodes = Eigen::MatrixXd::Zero(3 * nn, N);
  for (const auto& [id, i] : index) md.nodes.row(i) = (d.nodes.at(id) - cm).transpose();
  for (int k = 0; k < N; ++k) {
    const auto& u = r.frd[r.elastic[k]];
    for (const auto& [id, i] : index) {
      const auto it = u.find(id);
      if (it == u.end())
        throw sail::IoError(d.path + ": node " + std::to_string(id) +
                            " has no displacement in the results (modeShapes checks every "
                            "node: not reached)");
      md.Phi_nodes.block(3 * i, k, 3, 1) = it->second;
    }
  }
  std::vector<std::string> sets = o.membrane_sets;
  std::set<int> memb;
  if (sets.empty()) {
    for (const ccx::Element& e : d.elements)
      if (ccx::isMembraneType(e.type)) memb.insert(e.id);
  } else {
    for (std::string s : sets) {
      for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      const auto it = d.elsets.find(s);
      if (it == d.elsets.end())
        throw sail::InputError(d.path + ": membrane element set '" + s + "' is not defined");
      for (int e : it->second) {
        if (!ccx::isMembraneType(d.elements[d.element_index.at(e)].type))
          throw sail::InputError(d.path + ": element " + std::to_string(e) + " of set '" + s +
                                 "' is not a membrane/shell element");
        memb.insert(e);
      }
    }
  }
  if (memb.empty()) throw sail::InputError(d.path + ": no membrane elements (M3D3, M3D4, S3, S4)");
  for (int id : memb) {
    const ccx::Element& e = d.elements[d.element_index.at(id)];
    tri.push_back({index.at(e.nodes[0]), index.at(e.nodes[1]), index.at(e.nodes[2])});
    if (ccx::cornersOf(e.type) == 4)
      tri.push_back({index.at(e.nodes[0]), index.at(e.nodes[2]), index.at(e.nodes[3])});
  }
  md.triangles.resize(tri.size(), 3);
  for (size_t t = 0; t < tri.size(); ++t)
    for (int a = 0; a < 3; ++a) md.triangles(t, a) = tri[t][a];
  std::vector<std::array<int, 2>> seg;
  const auto booms = d.elsets.find("BOOMS");
  for (const ccx::Element& e : d.elements) {
    if (!ccx::isBeamType(e.type)) continue;
    if (booms != d.elsets.end() &&
        std::find(booms->second.begin(), booms->second.end(), e.id) == booms->second.end())
      continue;
    // B32: end, middle, end.
    std::vector<int> order = e.nodes;
    if (order.size() == 3) order = {e.nodes[0], e.nodes[1], e.nodes[2]};
    for (size_t a = 0; a + 1 < order.size(); ++a)
      seg.push_back({index.at(order[a]), index.at(order[a + 1])});
  }
  md.boom_segments.resize(seg.size(), 2);
  for (size_t s = 0; s < seg.size(); ++s)
    for (int a = 0; a < 2; ++a) md.boom_segments(s, a) = seg[s][a];
}

/// Q_hat (consistent loads of a unit traction, A/3 per vertex), area, first moment and the
/// quadrant of each triangle (the sector between tip j and tip j+1 holding its centroid).
void fillSrpLoads(ModalModelData& md, const std::vector<std::array<int, 3>>& tri,
                  const Eigen::Vector3d& hub_rel) {
  const int N = static_cast<int>(md.omega.size());
  md.Q_hat = Eigen::MatrixXd::Zero(N, 3);
  md.area = 0;
  md.area_first_moment.setZero();
  md.triangle_quadrant.resize(tri.size());
  std::array<double, 4> ang{};
  for (int i = 0; i < 4; ++i)
    ang[i] = std::atan2(md.p_tip_B(i, 1) - hub_rel.y(), md.p_tip_B(i, 0) - hub_rel.x());
  for (size_t t = 0; t < tri.size(); ++t) {
    const Eigen::Vector3d a = md.nodes.row(tri[t][0]), b = md.nodes.row(tri[t][1]),
                          c = md.nodes.row(tri[t][2]);
    const double A = 0.5 * (b - a).cross(c - a).norm();
    md.area += A;
    const Eigen::Vector3d g = (a + b + c) / 3.0;
    md.area_first_moment += A * g;
    for (int v = 0; v < 3; ++v)
      md.Q_hat += A / 3.0 * md.Phi_nodes.middleRows(3 * tri[t][v], 3).transpose();
    // Quadrant: the sector between tip j and tip j+1 (counter-clockwise) holding the centroid.
    const double th = std::atan2(g.y() - hub_rel.y(), g.x() - hub_rel.x());
    int q = 1;
    for (int j = 0; j < 4; ++j) {
      const double span =
          std::remainder(ang[(j + 1) % 4] - ang[j] - sail::kPi, 2 * sail::kPi) + sail::kPi;
      const double rel = std::remainder(th - ang[j] - sail::kPi, 2 * sail::kPi) + sail::kPi;
      if (rel <= span) {
        q = j + 1;
        break;
      }
    }
    md.triangle_quadrant[t] = q;
  }
}

/// Hub rows (rotation by a rigid fit to the HUB set), s1 rows.
void fillOutputRows(const ccx::Deck& d, const Results& r, const std::vector<int>& hub,
                    const Eigen::Vector3d& cm, const std::map<int, int>& index,
                    CalculixImportReport& rep, ModalModelData& md) {
  const int N = static_cast<int>(md.omega.size());
  auto phiAt = [&](int id) -> Eigen::MatrixXd {
    return md.Phi_nodes.middleRows(3 * index.at(id), 3);
  };
  md.S_U = phiAt(hub[0]);
  md.S_Theta = Eigen::MatrixXd::Zero(3, N);
  bool rot = true;
  for (int k = 0; k < N && rot; ++k) {
    Eigen::Vector3d th;
    rot = hubRotation(d, hub, r.frd[r.elastic[k]], th);
    if (rot) md.S_Theta.col(k) = th;
  }
  if (!rot) {
    md.S_Theta.setZero();
    rep.warnings.push_back(
        "node set HUB has fewer than 3 non-collinear nodes: hub rotation "
        "S_Theta written as zeros");
  }
  const auto s1 = d.nsets.find("S1");
  if (s1 != d.nsets.end() && !s1->second.empty()) {
    md.S_s1 = Eigen::MatrixXd::Zero(3, N);
    md.p_s1_B.setZero();
    for (int id : s1->second) {
      md.S_s1 += phiAt(id) / double(s1->second.size());
      md.p_s1_B += (d.nodes.at(id) - cm) / double(s1->second.size());
    }
  } else {
    const Eigen::Vector3d mid = 0.5 * (md.p_tip_B.row(0) + md.p_tip_B.row(1)).transpose();
    int best = d.nodes.begin()->first;
    for (const auto& [id, p] : d.nodes)
      if ((p - cm - mid).norm() < (d.nodes.at(best) - cm - mid).norm()) best = id;
    md.S_s1 = phiAt(best);
    md.p_s1_B = d.nodes.at(best) - cm;
    rep.warnings.push_back("no node set S1: s1 is node " + std::to_string(best) +
                           ", the node nearest the midpoint of TIP1 and TIP2");
  }
}

void fillContract(const ccx::Deck& d, const Results& r, const CalculixImportOptions& o, double m,
                  const Eigen::Vector3d& cm, const Eigen::Matrix3d& J, CalculixImportReport& rep,
                  ModalModelData& md) {
  const int N = static_cast<int>(r.elastic.size());
  std::map<int, int> index;
  for (const auto& [id, p] : d.nodes) index.emplace(id, static_cast<int>(index.size()));
  md.mass = m;
  md.inertia = J;
  md.omega.resize(N);
  for (int k = 0; k < N; ++k) md.omega[k] = std::sqrt(r.lambda[k]);
  md.zeta = Eigen::VectorXd::Zero(N);
  md.mode_character.assign(N, "calculix");
  std::vector<std::array<int, 3>> tri;
  fillMesh(d, r, index, cm, o, md, tri);
  auto phiAt = [&](int id) -> Eigen::MatrixXd {
    return md.Phi_nodes.middleRows(3 * index.at(id), 3);
  };

  const std::vector<int>& hub = requireSet(d, "HUB");
  const Eigen::Vector3d p_hub = d.nodes.at(hub[0]);
  double Lb = 0;
  md.B_hat.resize(N, kNumVaneForces);
  for (int i = 0; i < kNumVanes; ++i) {
    const int tip = requireSet(d, "TIP" + std::to_string(i + 1))[0];
    const Eigen::Vector3d p = d.nodes.at(tip);
    Eigen::Vector3d x = p - p_hub;
    x.z() = 0;
    if (!(x.norm() > 0))
      throw sail::InputError(d.path + ": TIP" + std::to_string(i + 1) +
                             " lies on the hub's x3 axis (no K frame)");
    Lb += (p - p_hub).norm() / kNumVanes;
    x.normalize();
    const Eigen::Matrix3d R = calcR_BK_ofBoom(x);
    md.p_tip_B.row(i) = (p - cm).transpose();
    const Eigen::MatrixXd ph = phiAt(tip);
    for (int c = 0; c < 3; ++c) {
      md.B_U.col(3 * i + c) = R.col(c);
      md.B_Theta.col(3 * i + c) = (p - cm).cross(R.col(c));
      md.B_hat.col(3 * i + c) = ph.transpose() * R.col(c);
    }
    if (i == 0) md.S_b1_tip = ph;
  }
  md.R = calcR(selectLateralColumns(md.B_Theta, md.lateral_columns));
  fillSrpLoads(md, tri, p_hub - cm);
  fillOutputRows(d, r, hub, cm, index, rep, md);
  md.boom_length = Lb;
  md.vane_area = o.vane_area;
}

/// The sets and steps the importer needs (InputError naming the set or the step's line).
void checkDeck(const ccx::Deck& d) {
  requireSet(d, "HUB");
  for (int i = 1; i <= 4; ++i) requireSet(d, "TIP" + std::to_string(i));
  if (d.frequency_step_line == 0)
    throw sail::InputError(d.path +
                           ": no *FREQUENCY step (the importer reads the modes "
                           "of a *STEP ... *FREQUENCY ... *END STEP)");
  if (d.static_step_line > 0 && !d.frequency_perturbation)
    throw sail::InputError(d.path + ":" + std::to_string(d.frequency_step_line) +
                           ": *FREQUENCY: the frequency step follows a *STATIC pre-stress step "
                           "but its *STEP card lacks PERTURBATION (the pre-stress would be "
                           "ignored)");
}

}  // namespace

CalculixImport importCalculix(const std::string& deck_path, const CalculixImportOptions& o,
                              const std::function<void(const std::string&)>& log) {
  auto say = [&](const std::string& s) {
    if (log) log(s);
  };
  if (!(o.time_unit > 0) || !(o.thickness_scale > 0) || !(o.vane_area > 0) || o.modes < 0 ||
      !(o.rigid_tol > 0))
    throw sail::InputError(
        "calculix import: time unit, thickness scale, vane area and "
        "rigid tolerance must be > 0, modes >= 0");
  CalculixImport out;
  CalculixImportReport& rep = out.report;
  std::vector<ccx::LineOrigin> origin;
  const std::string text = ccx::expandIncludes(readText(deck_path), deck_path, origin);
  ccx::Deck d;
  ElementMass em;
  try {
    d = ccx::parseDeck(text, deck_path);
    checkDeck(d);
    em = calcElementMass(d);
  } catch (const sail::InputError& e) {
    throw sail::InputError(ccx::relocateMessage(e.what(), deck_path, origin));
  }
  rep.deck_nodes = static_cast<int>(d.nodes.size());
  rep.deck_elements = static_cast<int>(d.elements.size());
  std::string base = o.results_base;
  RunSets sets;
  if (base.empty()) {
    const std::string run_text = runCopy(text, d, em.other_ids, sets);
    say("running " + o.ccx + " on " + deck_path + " (" + std::to_string(rep.deck_nodes) +
        " nodes, " + std::to_string(rep.deck_elements) + " elements)...");
    base = runCcx(run_text, deck_path, o, rep);
    say("ccx: " + sail::formatNumber(rep.ccx_seconds) + " s");
  }
  const Results r = readResults(base, d, o, sets, rep);
  checkPrestress(d, r.dat, rep);
  double m = 0;
  Eigen::Vector3d cm;
  Eigen::Matrix3d J;
  calcMassProperties(d, r, o, em, rep, m, cm, J);
  fillContract(d, r, o, m, cm, J, rep, out.data);
  ModalModelData& md = out.data;
  md.sail_parameters = o.sail_parameters.empty() ? text : o.sail_parameters;
  md.provenance.software = o.software + " " + SAIL_VERSION + " (CalculiX)";
  md.provenance.created_utc = detail::utcNow();
  md.provenance.source_file = deck_path;
  {
    std::ostringstream os;
    os << "solver=calculix modes=" << md.omega.size() << " time_unit=" << o.time_unit
       << " thickness_scale=" << o.thickness_scale << " rigid_modes=" << rep.rigid_modes
       << " mass_source=" << (rep.mass_source.rfind("ccx", 0) == 0 ? "matrix" : "elements");
    if (!o.command_line.empty()) os << " command=\"" << o.command_line << "\"";
    md.provenance.options = os.str();
  }
  validateModalModel(md, deck_path);
  if (o.keep_scratch && !rep.run_dir.empty()) say("run folder kept: " + rep.run_dir);
  if (!o.keep_scratch && o.results_base.empty() && !rep.run_dir.empty()) {
    std::error_code ec;
    fs::remove_all(rep.run_dir, ec);
    rep.run_dir.clear();
  }
  return out;
}

namespace {

/// One deck of \p fem written into a fresh private folder, ccx run on it and imported.
CalculixImport runSailDeck(const SailFem& fem, int modes, const CalculixDeckOptions& dopt,
                           CalculixImportOptions io,
                           const std::function<void(const std::string&)>& log) {
  const std::string deck = writeCalculixDeck(fem, dopt);
  const std::string dir =
      makeRunFolder(calculixScratchParent(io.scratch_parent, io.keep_scratch), "sail_deck_");
  const std::string path = dir + "/" + fem.sail.name + ".inp";
  writeFileAtomically(path, deck, "the deck");
  if (log && io.keep_scratch) log("deck: " + path);
  io.scratch_parent = dir;  // the ccx run folder too goes with the deck's (also on errors)
  io.time_unit = dopt.time_unit;
  io.thickness_scale = dopt.membrane_thickness / fem.sail.membrane.thickness;
  io.vane_area = fem.sail.vaneArea();
  io.modes = modes;
  if (io.sail_parameters.empty())
    io.sail_parameters = fem.sail.source_text.empty() ? toYaml(fem.sail) : fem.sail.source_text;
  try {
    CalculixImport out = importCalculix(path, io, log);
    std::error_code ec;
    if (!io.keep_scratch) fs::remove_all(dir, ec);
    return out;
  } catch (...) {
    std::error_code ec;
    if (!io.keep_scratch) fs::remove_all(dir, ec);
    throw;
  }
}

}  // namespace

CalculixImport exportSailWithCalculix(const SailFem& fem, int modes,
                                      const CalculixDeckOptions& deck_options,
                                      CalculixImportOptions io,
                                      const std::function<void(const std::string&)>& log) {
  CalculixDeckOptions dopt = deck_options;
  dopt.frequencies = modes + 6;
  if (!fem.sail.scalloped()) return runSailDeck(fem, modes, dopt, io, log);
  // Scalloped decks (docs/calculix.md, "A ccx 2.20 degeneracy"): on rare meshes ccx's
  // expansion of one M3D3 at a given equivalent thickness spoils a rigid mode (a tie that a
  // 1e-9 m change of one node breaks). A free-free sail has exactly 6; otherwise the deck is
  // run once more at 0.9 t', on which nothing physical depends.
  std::string failure;
  for (int attempt = 0; attempt < 2; ++attempt) {
    try {
      CalculixImport out = runSailDeck(fem, modes, dopt, io, log);
      if (out.report.rigid_modes == 6) {
        if (!failure.empty()) out.report.warnings.push_back(failure);
        return out;
      }
      failure = std::to_string(out.report.rigid_modes) + " rigid modes instead of 6";
    } catch (const NumericalError& e) {
      failure = e.what();
    }
    failure = "ccx at equivalent thickness " + formatNumber(dopt.membrane_thickness) +
              " m: " + failure + "; rerun at " + formatNumber(0.9 * dopt.membrane_thickness) + " m";
    if (attempt == 0 && log) log("warning: " + failure);
    dopt.membrane_thickness *= 0.9;
  }
  throw NumericalError(fem.sail.source_file +
                       ": CalculiX found no 6 rigid modes at two "
                       "equivalent thicknesses (" +
                       failure + "); try --ccx-thickness");
}

}  // namespace sail
