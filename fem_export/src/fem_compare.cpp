#include "sail/fem_export/fem_compare.h"
#include "sail/geometry/constants.h"
#include "sail/common/errors.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <tuple>
#include <unordered_map>

namespace sail {

namespace {

/// For each node of a, the nearest node of b within tol (-1 if none); hash grid of cell tol.
std::vector<int> matchNodes(const ModalModelData& a, const ModalModelData& b, double tol,
                            double& max_dist) {
  auto key = [&](long long i, long long j, long long k) {
    return (i * 73856093LL) ^ (j * 19349663LL) ^ (k * 83492791LL);
  };
  std::unordered_multimap<long long, int> grid;
  auto cell = [&](const Eigen::Vector3d& p) {
    return std::make_tuple((long long)std::floor(p.x() / tol), (long long)std::floor(p.y() / tol),
                           (long long)std::floor(p.z() / tol));
  };
  for (int j = 0; j < b.nodes.rows(); ++j) {
    const auto [x, y, z] = cell(b.nodes.row(j).transpose());
    grid.emplace(key(x, y, z), j);
  }
  // One-to-one: the nearest unused node of b; among equally near ones (coincident nodes,
  // e.g. the free edges of neighbouring quadrants) the lowest index, so that two models with
  // the same node order match coincident nodes in order.
  std::vector<int> m(a.nodes.rows(), -1);
  std::vector<bool> used(b.nodes.rows(), false);
  max_dist = 0;
  for (int i = 0; i < a.nodes.rows(); ++i) {
    const Eigen::Vector3d p = a.nodes.row(i).transpose();
    const auto [x, y, z] = cell(p);
    double best = tol;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto range = grid.equal_range(key(x + dx, y + dy, z + dz));
          for (auto it = range.first; it != range.second; ++it) {
            if (used[it->second]) continue;
            const double d = (b.nodes.row(it->second).transpose() - p).norm();
            const bool tie = std::abs(d - best) <= 1e-9 * tol;
            if ((d < best && !tie) || (d <= best && (m[i] < 0 || (tie && it->second < m[i])))) {
              best = std::min(best, d);
              m[i] = it->second;
            }
          }
        }
    if (m[i] >= 0) {
      used[m[i]] = true;
      max_dist = std::max(max_dist, best);
    }
  }
  return m;
}

/// ModelComparison::group_first and group_mac (after the pairing).
void fillDegenerateGroups(ModelComparison& c) {
  const int na = static_cast<int>(c.f_a.size());
  c.group_first.assign(na, 0);
  c.group_mac.assign(na, 0.0);
  for (int i0 = 0; i0 < na;) {
    int i1 = i0 + 1;
    while (i1 < na && std::abs(c.f_a[i1] - c.f_a[i0]) <= kDegenerateFrequencyTol * c.f_a[i0]) ++i1;
    double sum = 0;
    for (int i = i0; i < i1; ++i)
      for (int k = i0; k < i1; ++k)
        if (c.pair[k] >= 0) sum += c.mac(i, c.pair[k]);
    for (int i = i0; i < i1; ++i) {
      c.group_first[i] = i0;
      c.group_mac[i] = sum / (i1 - i0);
    }
    i0 = i1;
  }
}

}  // namespace

ModelComparison compareModalModels(const ModalModelData& a, const ModalModelData& b,
                                   double tol) {
  ModelComparison c;
  const int na = static_cast<int>(a.omega.size()), nb = static_cast<int>(b.omega.size());
  c.f_a = a.omega / (2 * sail::kPi);
  c.f_b = b.omega / (2 * sail::kPi);
  c.mass_a = a.mass;
  c.mass_b = b.mass;
  c.inertia_a = a.inertia;
  c.inertia_b = b.inertia;
  if (tol <= 0) {
    double r = 0;
    for (int i = 0; i < a.nodes.rows(); ++i) r = std::max(r, a.nodes.row(i).norm());
    for (int i = 0; i < b.nodes.rows(); ++i) r = std::max(r, b.nodes.row(i).norm());
    tol = 1e-4 * std::max(r, 1e-30);
  }
  const std::vector<int> m = matchNodes(a, b, tol, c.max_match_distance);
  std::vector<int> ia, ib;
  for (size_t i = 0; i < m.size(); ++i)
    if (m[i] >= 0) {
      ia.push_back(static_cast<int>(i));
      ib.push_back(m[i]);
    }
  c.common_nodes = static_cast<int>(ia.size());
  if (c.common_nodes < 3)
    throw sail::InputError("fem_compare: only " + std::to_string(c.common_nodes) +
                           " nodes match within " + sail::formatNumber(tol) +
                           " m (are the models of the same structure, in the same frame?)");
  Eigen::MatrixXd Pa(3 * ia.size(), na), Pb(3 * ia.size(), nb);
  for (size_t i = 0; i < ia.size(); ++i) {
    Pa.middleRows(3 * i, 3) = a.Phi_nodes.middleRows(3 * ia[i], 3);
    Pb.middleRows(3 * i, 3) = b.Phi_nodes.middleRows(3 * ib[i], 3);
  }
  const Eigen::MatrixXd ab = Pa.transpose() * Pb;
  const Eigen::VectorXd aa = Pa.colwise().squaredNorm().transpose();
  const Eigen::VectorXd bb = Pb.colwise().squaredNorm().transpose();
  c.mac.resize(na, nb);
  for (int i = 0; i < na; ++i)
    for (int j = 0; j < nb; ++j)
      c.mac(i, j) = aa[i] > 0 && bb[j] > 0 ? ab(i, j) * ab(i, j) / (aa[i] * bb[j]) : 0.0;
  // Greedy one-to-one pairing by decreasing MAC.
  std::vector<std::tuple<double, int, int>> all;
  all.reserve(size_t(na) * nb);
  for (int i = 0; i < na; ++i)
    for (int j = 0; j < nb; ++j) all.emplace_back(c.mac(i, j), i, j);
  std::sort(all.begin(), all.end(), [](const auto& x, const auto& y) {
    return std::get<0>(x) > std::get<0>(y);
  });
  c.pair.assign(na, -1);
  c.pair_mac.assign(na, 0.0);
  std::vector<bool> used(nb, false);
  for (const auto& [v, i, j] : all) {
    if (c.pair[i] >= 0 || used[j]) continue;
    c.pair[i] = j;
    c.pair_mac[i] = v;
    used[j] = true;
  }
  double bmax = 1e-300, qmax = 1e-300;
  for (int i = 0; i < na; ++i) {
    bmax = std::max(bmax, a.B_hat.row(i).norm());
    qmax = std::max(qmax, a.Q_hat.row(i).norm());
  }
  c.bhat_diff.assign(na, NAN);
  c.qhat_diff.assign(na, NAN);
  for (int i = 0; i < na; ++i) {
    const int j = c.pair[i];
    if (j < 0) continue;
    const double s = ab(i, j) >= 0 ? 1.0 : -1.0;
    c.bhat_diff[i] = (a.B_hat.row(i) - s * b.B_hat.row(j)).norm() / bmax;
    c.qhat_diff[i] = (a.Q_hat.row(i) - s * b.Q_hat.row(j)).norm() / qmax;
  }
  fillDegenerateGroups(c);
  return c;
}

double richardsonExtrapolate(const std::vector<double>& h, const std::vector<double>& f,
                             double p_default, double* p_out) {
  if (h.size() != f.size() || h.size() < 2)
    throw sail::InputError("richardsonExtrapolate: need 2 or 3 (h, f) values");
  double p = p_default;
  const size_t n = h.size();
  if (n >= 3) {
    // (f0 - f1) / (f1 - f2) = (h0^p - h1^p) / (h1^p - h2^p), solved by bisection in p.
    const double d1 = f[n - 3] - f[n - 2], d2 = f[n - 2] - f[n - 1];
    if (d1 * d2 > 0) {
      const double target = d1 / d2;
      auto ratio = [&](double q) {
        return (std::pow(h[n - 3], q) - std::pow(h[n - 2], q)) /
               (std::pow(h[n - 2], q) - std::pow(h[n - 1], q));
      };
      double lo = 0.25, hi = 4.0;  // ratio increases with q for h descending
      if (target <= ratio(lo)) p = lo;
      else if (target >= ratio(hi)) p = hi;
      else {
        for (int it = 0; it < 100; ++it) {
          const double mid = 0.5 * (lo + hi);
          (ratio(mid) < target ? lo : hi) = mid;
        }
        p = 0.5 * (lo + hi);
      }
    }
  }
  if (p_out) *p_out = p;
  const double r = std::pow(h[n - 1], p) / (std::pow(h[n - 2], p) - std::pow(h[n - 1], p));
  return f[n - 1] - (f[n - 2] - f[n - 1]) * r;
}

}  // namespace sail
