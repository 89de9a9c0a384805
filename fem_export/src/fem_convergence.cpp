#include "sail/fem_export/fem_convergence.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "sail/common/errors.h"
#include "sail/fem_export/sail_fem.h"
#include "sail/geometry/constants.h"

namespace sail {

namespace {

using Log = std::function<void(const std::string&)>;

/// The sail of each level and the mesh parameters. Straight edges: n, 2n, 3n divisions at the
/// base mesh's corner-force scale. Scalloped edges: element sizes h, h/2, h/4 (the imposed
/// uniform pre-stress does not depend on the mesh, so nothing needs holding fixed).
std::vector<SailDescription> levelSails(SailDescription sail, int levels, ConvergenceStudy& st) {
  std::vector<SailDescription> out;
  st.scalloped = sail.scalloped();
  if (st.scalloped) {
    const double h = sail.membrane.element_size;
    for (int L = 0; L < levels; ++L) {
      sail.membrane.element_size = h / (1 << L);
      st.mesh_parameter.push_back(sail.membrane.element_size);
      st.h.push_back(1.0 / (1 << L));
      out.push_back(sail);
    }
    return out;
  }
  const int n = sail.membrane.divisions;
  if (!(sail.corner_force_scale > 0)) sail.corner_force_scale = buildSailFem(sail).prestress.c;
  st.c = sail.corner_force_scale;
  for (int L = 1; L <= levels; ++L) {
    sail.membrane.divisions = L * n;
    st.mesh_parameter.push_back(L * n);
    st.h.push_back(1.0 / L);
    out.push_back(sail);
  }
  return out;
}

std::string levelName(const ConvergenceStudy& st, int L) {
  char buf[64];
  if (st.scalloped)
    std::snprintf(buf, sizeof buf, "element size %.4g m", st.mesh_parameter[L]);
  else
    std::snprintf(buf, sizeof buf, "%d divisions", static_cast<int>(st.mesh_parameter[L]));
  return buf;
}

/// Largest of the six rigid-mode frequencies the eigen-solver found, over the first elastic one.
double rigidRatio(const ExportReport& rep, const ModalModelData& d) {
  if (d.omega.size() == 0) return 0;
  return std::sqrt(rep.near_zero.cwiseAbs().maxCoeff()) / d.omega[0];
}

/// The model of every level (the base with \p modes modes, the finer ones with 20 more), the
/// rigid-mode check of each, and the shift used on the base mesh.
std::vector<ModalModelData> exportLevels(const std::vector<SailDescription>& sails, int modes,
                                         const ExportOptions& options, ConvergenceStudy& st,
                                         const Log& log) {
  std::vector<ModalModelData> models;
  for (size_t L = 0; L < sails.size(); ++L) {
    if (log)
      log("convergence: " + levelName(st, static_cast<int>(L)) +
          (st.scalloped ? "" : " at c = " + formatNumber(st.c) + " N/m") + "...");
    ExportOptions o = options;
    o.selection = ModeSelection::Count;
    o.static_correction = false;
    o.modes = L == 0 ? modes : modes + 20;  // spare modes so that reordered ones still pair
    SailModalExport ex = exportSailModalModel(buildSailFem(sails[L]), o);
    st.rigid_ratio.push_back(rigidRatio(ex.report, ex.data));
    if (L == 0) st.shift = ex.report.shift;
    models.push_back(std::move(ex.data));
  }
  return models;
}

/// The frequency and the cluster subspace MAC of each base mode's partner on every level.
void pairWithBase(const std::vector<ModalModelData>& models, int modes, ConvergenceStudy& st) {
  const int levels = static_cast<int>(models.size());
  st.f.assign(levels, Eigen::VectorXd::Constant(modes, NAN));
  st.mac.assign(levels, Eigen::VectorXd::Ones(modes));
  st.f[0] = models[0].omega / (2 * kPi);
  CompareOptions co;
  co.cluster_tol = st.cluster_tol;
  for (int L = 1; L < levels; ++L) {
    const ModelComparison c = compareModalModels(models[0], models[L], co);
    if (L == 1) st.clusters = c.clusters_a;
    for (int k = 0; k < modes; ++k) {
      if (c.cluster_partner[k] >= 0) st.f[L][k] = c.f_b[c.cluster_partner[k]];
      st.mac[L][k] = c.subspace_mac[k];
    }
  }
}

/// Richardson limit, observed order (three levels, changes of one sign), last change and the
/// extrapolated error of every base mode.
void extrapolateModes(ConvergenceStudy& st) {
  const int levels = static_cast<int>(st.f.size()), modes = static_cast<int>(st.f[0].size());
  st.f_extrapolated.resize(modes);
  st.order = Eigen::VectorXd::Constant(modes, NAN);
  st.relative_change.resize(modes);
  st.extrapolated_error.resize(modes);
  st.unconverged.clear();
  for (int k = 0; k < modes; ++k) {
    std::vector<double> f;
    for (int L = 0; L < levels; ++L) f.push_back(st.f[L][k]);
    double p = 2;
    st.f_extrapolated[k] = richardsonExtrapolate(st.h, f, 2.0, &p);
    if (levels == 3 && (f[0] - f[1]) * (f[1] - f[2]) > 0) st.order[k] = p;
    st.relative_change[k] = (f[levels - 1] - f[levels - 2]) / f[levels - 2];
    st.extrapolated_error[k] =
        std::abs(f[levels - 1] - st.f_extrapolated[k]) / st.f_extrapolated[k];
    if (!(std::abs(st.relative_change[k]) <= st.tol)) st.unconverged.push_back(k);
  }
}

/// The base mesh solved again at four times the shift: frequencies and subspaces must agree
/// (the base's modes against their partner clusters of the second solve).
void checkShift(const SailDescription& base_sail, int modes, const ExportOptions& options,
                ConvergenceStudy& st, const Log& log) {
  ExportOptions o = options;
  o.selection = ModeSelection::Count;
  o.static_correction = false;
  o.modes = modes + 4;  // so that a degenerate pair cut at the end of the base is whole here
  o.shift = 4 * st.shift;
  st.shift_other = o.shift;
  if (log) log("convergence: base mesh again at shift " + formatNumber(o.shift) + " rad^2/s^2...");
  const ModalModelData other = exportSailModalModel(buildSailFem(base_sail), o).data;
  CompareOptions co;
  co.cluster_tol = st.cluster_tol;
  const ModelComparison c = compareModalModels(st.base, other, co);
  st.shift_max_frequency_diff = 0;
  st.shift_min_subspace_mac = 1;
  for (int k = 0; k < modes; ++k) {
    st.shift_max_frequency_diff =
        std::max(st.shift_max_frequency_diff, std::abs(c.f_b[k] - c.f_a[k]) / c.f_a[k]);
    if (c.cluster_partner[k] != k) st.shift_min_subspace_mac = 0;  // another mode order
    const double m = std::isnan(c.subspace_mac[k]) ? 0.0 : c.subspace_mac[k];
    st.shift_min_subspace_mac = std::min(st.shift_min_subspace_mac, m);
  }
}

/// What keeps base mode k from being converged ("" if nothing; the rule of the header).
std::string whyNotConverged(const ConvergenceStudy& st, int k) {
  const int levels = static_cast<int>(st.f.size());
  char buf[128];
  for (int L = 1; L < levels; ++L) {
    if (std::isnan(st.f[L][k]) || std::isnan(st.mac[L][k]))
      return "no partner on level " + std::to_string(L + 1);
    if (!(st.mac[L][k] >= kMinPairSubspaceMac)) {
      std::snprintf(buf, sizeof buf, "subspace MAC %.3f on level %d", st.mac[L][k], L + 1);
      return buf;
    }
  }
  const double change = std::abs(st.relative_change[k]);
  if (!(change < st.tol)) {
    std::snprintf(buf, sizeof buf, "change %.2f %%", 100 * change);
    return buf;
  }
  const bool small = change < 0.1 * st.tol && st.extrapolated_error[k] < st.tol;
  const double p = st.order[k];
  if (levels < 3) return small ? "" : "two levels: change >= 0.1 %";
  if (std::isnan(p)) return small ? "" : "changes of both signs";
  if (p >= kMinPlausibleOrder && p <= kMaxPlausibleOrder) return "";
  if (small) return "";
  std::snprintf(buf, sizeof buf, "order p = %.2f", p);
  return buf;
}

/// Verdict and participation rank of every base mode.
void judgeModes(ConvergenceStudy& st) {
  const int modes = static_cast<int>(st.f[0].size());
  st.converged.resize(modes);
  st.why_not.assign(modes, "");
  for (int k = 0; k < modes; ++k) {
    st.why_not[k] = whyNotConverged(st, k);
    st.converged[k] = st.why_not[k].empty() ? 1 : 0;
  }
  calcModeParticipation(st.base, st.clusters, st.input_participation, st.output_participation);
  std::vector<int> order(modes);
  std::iota(order.begin(), order.end(), 0);
  auto score = [&](int k) {
    return std::max(st.input_participation[k], st.output_participation[k]);
  };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return score(a) > score(b); });
  st.rank.assign(modes, 0);
  for (int r = 0; r < modes; ++r) st.rank[order[r]] = r + 1;
}

}  // namespace

void calcModeParticipation(const ModalModelData& d, const std::vector<ModeCluster>& clusters,
                           Eigen::VectorXd& input, Eigen::VectorXd& output) {
  const Eigen::Index n = d.omega.size();
  Eigen::VectorXd in2(n), out2(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    in2[k] = d.B_hat.row(k).squaredNorm();
    double tips = 0;
    for (int c : d.lateral_columns) tips += d.B_hat(k, c) * d.B_hat(k, c);
    out2[k] = tips + d.S_U.col(k).squaredNorm();
  }
  input.resize(n);
  output.resize(n);
  for (const ModeCluster& c : clusters) {
    if (c.first + c.size > n) continue;
    const double i_rms = std::sqrt(in2.segment(c.first, c.size).mean());
    const double o_rms = std::sqrt(out2.segment(c.first, c.size).mean());
    input.segment(c.first, c.size).setConstant(i_rms);
    output.segment(c.first, c.size).setConstant(o_rms);
  }
  if (n > 0 && input.maxCoeff() > 0) input /= input.maxCoeff();
  if (n > 0 && output.maxCoeff() > 0) output /= output.maxCoeff();
}

ConvergenceStudy runConvergenceStudy(SailDescription sail, int modes, int levels,
                                     const ExportOptions& options, double tol, const Log& log,
                                     double cluster_tol) {
  if (levels < 2 || levels > 3)
    throw InputError("convergence: levels = " + std::to_string(levels) + " out of range [2, 3]");
  ConvergenceStudy st;
  st.tol = tol;
  st.cluster_tol = cluster_tol;
  const std::vector<SailDescription> sails = levelSails(sail, levels, st);
  std::vector<ModalModelData> models = exportLevels(sails, modes, options, st, log);
  pairWithBase(models, modes, st);
  extrapolateModes(st);
  st.base = std::move(models[0]);
  models.clear();
  checkShift(sails[0], modes, options, st, log);
  judgeModes(st);
  return st;
}

ModeConvergence toModeConvergence(const ConvergenceStudy& s) {
  ModeConvergence c;
  c.family = s.scalloped ? "scalloped" : "straight";
  c.mesh_parameter = Eigen::Map<const Eigen::VectorXd>(
      s.mesh_parameter.data(), static_cast<Eigen::Index>(s.mesh_parameter.size()));
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "fem_export --convergence: paired on every finer level with cluster subspace MAC "
                ">= %.2g, |change| between the last two levels < %.3g, and observed order p in "
                "[%.2g, %.2g] (three levels, changes of one sign) or |change| < %.3g with a "
                "Richardson error < %.3g (docs/fem_validation.md, 'A verdict per mode')",
                kMinPairSubspaceMac, s.tol, kMinPlausibleOrder, kMaxPlausibleOrder, 0.1 * s.tol,
                s.tol);
  c.criterion = buf;
  c.converged = s.converged;
  c.relative_change = s.relative_change;
  c.extrapolated_error = s.extrapolated_error;
  c.observed_order = s.order;
  c.subspace_mac = s.mac.back();
  c.frequency.resize(s.f[0].size(), static_cast<Eigen::Index>(s.f.size()));
  for (size_t L = 0; L < s.f.size(); ++L) c.frequency.col(static_cast<Eigen::Index>(L)) = s.f[L];
  return c;
}

namespace {

/// The observed order with two decimals, "-" when none was observed, in parentheses when the
/// fit hit a bound of richardsonExtrapolate ([0.25, 4]: no order visible).
std::string formatOrder(double p) {
  if (std::isnan(p)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, p <= 0.25 || p >= 4 ? "(%.2f)" : "%.2f", p);
  return buf;
}

std::string formatChecks(const ConvergenceStudy& s) {
  std::ostringstream os;
  char buf[512];
  os << "mesh convergence, "
     << (s.scalloped ? "scalloped edges (imposed uniform pre-stress)" : "straight edges");
  if (!s.scalloped) {
    std::snprintf(buf, sizeof buf, " at fixed c = %.7g N/m", s.c);
    os << buf;
  }
  os << ":";
  for (size_t L = 0; L < s.mesh_parameter.size(); ++L)
    os << (L ? ", " : " ") << levelName(s, static_cast<int>(L));
  os << "\nrigid modes: largest of the six rigid frequencies / first elastic one:";
  bool rigid_ok = true;
  for (double r : s.rigid_ratio) {
    std::snprintf(buf, sizeof buf, " %.2e", r);
    os << buf;
    rigid_ok = rigid_ok && r < kMaxRigidFrequencyRatio;
  }
  os << (rigid_ok ? " (< 1e-3: ok)\n" : " (NOT below 1e-3)\n");
  std::snprintf(buf, sizeof buf,
                "shift independence (base mesh): sigma = %.4g and %.4g rad^2/s^2 give max |df|/f = "
                "%.2e and min subspace MAC %.10f%s\n",
                s.shift, s.shift_other, s.shift_max_frequency_diff, s.shift_min_subspace_mac,
                s.shift_max_frequency_diff < 1e-8 && s.shift_min_subspace_mac > 1 - 1e-8
                    ? " (ok)"
                    : " (NOT independent to 1e-8)");
  os << buf;
  return os.str();
}

std::string formatTable(const ConvergenceStudy& s) {
  std::ostringstream os;
  char buf[256];
  const int levels = static_cast<int>(s.f.size());
  os << "frequencies [Hz] paired with the base mesh's modes (clusters of degenerate modes as "
        "subspaces)\n mode";
  for (int L = 0; L < levels; ++L) {
    std::snprintf(buf, sizeof buf, " %9s", ("f" + std::to_string(L + 1)).c_str());
    os << buf;
  }
  for (int L = 1; L < levels; ++L) {
    std::snprintf(buf, sizeof buf, " %8s", ("d" + std::to_string(L)).c_str());
    os << buf;
  }
  os << "   f_extrap      p  subMAC\n";
  for (int k = 0; k < s.f[0].size(); ++k) {
    std::snprintf(buf, sizeof buf, "%5d", k + 1);
    os << buf;
    for (int L = 0; L < levels; ++L) {
      std::snprintf(buf, sizeof buf, " %9.6f", s.f[L][k]);
      os << buf;
    }
    for (int L = 1; L < levels; ++L) {
      std::snprintf(buf, sizeof buf, " %+7.2f%%",
                    100 * (s.f[L][k] - s.f[L - 1][k]) / s.f[L - 1][k]);
      os << buf;
    }
    std::snprintf(buf, sizeof buf, " %10.6f %6s %7.4f\n", s.f_extrapolated[k],
                  formatOrder(s.order[k]).c_str(), s.mac[levels - 1][k]);
    os << buf;
  }
  if (!s.unconverged.empty()) {
    os << "warning: " << s.unconverged.size() << " of " << s.f[0].size()
       << " kept modes change by more than " << 100 * s.tol << " % between "
       << levelName(s, levels - 2) << " and " << levelName(s, levels - 1) << ":";
    for (size_t i = 0; i < s.unconverged.size(); ++i) os << ' ' << s.unconverged[i] + 1;
    os << "\n";
  }
  return os.str();
}

std::string formatVerdict(const ConvergenceStudy& s) {
  std::ostringstream os;
  char buf[256];
  const int modes = static_cast<int>(s.converged.size());
  os << "verdict per mode, ranked by participation (input: ||B_hat_k|| of the 12 vane forces; "
        "output: the measured rows, 8 lateral tip velocities B_hat_l,k and hub velocity S_U,k; "
        "cluster RMS, / max)\n";
  os << " rank mode    f1 [Hz]  input output   change      p extrap_err  subMAC  verdict\n";
  std::vector<int> by_rank(modes);
  for (int k = 0; k < modes; ++k) by_rank[s.rank[k] - 1] = k;
  for (int k : by_rank) {
    std::snprintf(buf, sizeof buf, "%5d %4d %10.6f %6.3f %6.3f %+7.2f%% %6s %9.3f%% %7.4f  %s\n",
                  s.rank[k], k + 1, s.f[0][k], s.input_participation[k], s.output_participation[k],
                  100 * s.relative_change[k], formatOrder(s.order[k]).c_str(),
                  100 * s.extrapolated_error[k], s.mac.back()[k],
                  s.converged[k] ? "converged" : ("NOT converged: " + s.why_not[k]).c_str());
    os << buf;
  }
  std::string yes, no;
  for (int k = 0; k < modes; ++k) (s.converged[k] ? yes : no) += " " + std::to_string(k + 1);
  os << "converged modes:" << (yes.empty() ? " none" : yes)
     << "\nnot converged:" << (no.empty() ? " none" : no) << "\n";
  return os.str();
}

}  // namespace

std::string formatConvergenceStudy(const ConvergenceStudy& s) {
  return formatChecks(s) + formatTable(s) + formatVerdict(s);
}

}  // namespace sail
