#include "sail/fem_export/fem_compare.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <tuple>
#include <unordered_map>

#include "sail/common/errors.h"
#include "sail/geometry/constants.h"

namespace sail {

namespace {

/// Per node: 0 for boom and hub nodes (and nodes of no element), else the quadrant 1..4 of the
/// membrane triangles it belongs to. Corner nodes (hub, tips) are boom nodes.
std::vector<int> nodeLabels(const ModalModelData& m) {
  std::vector<int> label(m.nodes.rows(), 0);
  for (Eigen::Index t = 0; t < m.triangles.rows(); ++t)
    for (int k = 0; k < 3; ++k) label[m.triangles(t, k)] = m.triangle_quadrant[t];
  for (Eigen::Index s = 0; s < m.boom_segments.rows(); ++s)
    for (int k = 0; k < 2; ++k) label[m.boom_segments(s, k)] = 0;
  return label;
}

/// For each node of a, the nearest node of b with the same label within tol (-1 if none);
/// hash grid of cell tol.
std::vector<int> matchNodes(const ModalModelData& a, const ModalModelData& b, double tol,
                            double& max_dist) {
  const std::vector<int> la = nodeLabels(a), lb = nodeLabels(b);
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
            if (used[it->second] || lb[it->second] != la[i]) continue;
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

/// Barycentric weights of the point of triangle (a, b, c) nearest to p (Voronoi regions of the
/// vertices, edges and face, in that order).
Eigen::Vector3d nearestPointWeights(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a, bp = p - b, cp = p - c;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap), d3 = ab.dot(bp), d4 = ac.dot(bp);
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
  if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
  if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
  const double vc = d1 * d4 - d3 * d2, vb = d5 * d2 - d1 * d6, va = d3 * d6 - d5 * d4;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return {1 - v, v, 0};
  }
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return {1 - w, 0, w};
  }
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0, 1 - w, w};
  }
  const double v = vb / (va + vb + vc), w = vc / (va + vb + vc);
  return {1 - v - w, v, w};
}

/// Default matching distance: 1e-4 of the larger model radius.
double defaultMatchTol(const ModalModelData& a, const ModalModelData& b) {
  double r = 0;
  for (int i = 0; i < a.nodes.rows(); ++i) r = std::max(r, a.nodes.row(i).norm());
  for (int i = 0; i < b.nodes.rows(); ++i) r = std::max(r, b.nodes.row(i).norm());
  return 1e-4 * std::max(r, 1e-30);
}

/// Orthonormal basis (left singular vectors above 1e-12 of the largest) of the columns of m.
Eigen::MatrixXd orthonormalBasis(const Eigen::MatrixXd& m) {
  if (m.cols() == 0 || m.rows() == 0) return Eigen::MatrixXd(m.rows(), 0);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(m, Eigen::ComputeThinU);
  const Eigen::VectorXd& s = svd.singularValues();
  int r = 0;
  while (r < s.size() && s[r] > 1e-12 * s[0]) ++r;
  return svd.matrixU().leftCols(r);
}

}  // namespace

TriangleLocator::TriangleLocator(const ModalModelData& m, int quadrant) : m_(&m) {
  Eigen::Vector2d hi = Eigen::Vector2d::Constant(-1e300);
  lo_ = Eigen::Vector2d::Constant(1e300);
  for (Eigen::Index t = 0; t < m.triangles.rows(); ++t) {
    if (m.triangle_quadrant[t] != quadrant) continue;
    tris_.push_back(static_cast<int>(t));
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d p = m.nodes.row(m.triangles(t, k)).head<2>().transpose();
      lo_ = lo_.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  if (tris_.empty()) return;
  const Eigen::Vector2d ext = (hi - lo_).cwiseMax(1e-12);
  // About two triangles per cell, at most 1000 x 1000 cells.
  cell_ = std::max(std::sqrt(2.0 * ext.x() * ext.y() / tris_.size()),
                   std::max(ext.x(), ext.y()) / 1000);
  nx_ = std::max(1, static_cast<int>(std::ceil(ext.x() / cell_)));
  ny_ = std::max(1, static_cast<int>(std::ceil(ext.y() / cell_)));
  grid_.assign(static_cast<size_t>(nx_) * ny_, {});
  auto clampCell = [](double v, int n) {
    return std::clamp(static_cast<int>(std::floor(v)), 0, n - 1);
  };
  for (int t : tris_) {
    Eigen::Vector2d tlo = Eigen::Vector2d::Constant(1e300), thi = -tlo;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d p = m.nodes.row(m.triangles(t, k)).head<2>().transpose();
      tlo = tlo.cwiseMin(p);
      thi = thi.cwiseMax(p);
    }
    const int x0 = clampCell((tlo.x() - lo_.x()) / cell_, nx_),
              x1 = clampCell((thi.x() - lo_.x()) / cell_, nx_);
    const int y0 = clampCell((tlo.y() - lo_.y()) / cell_, ny_),
              y1 = clampCell((thi.y() - lo_.y()) / cell_, ny_);
    for (int x = x0; x <= x1; ++x)
      for (int y = y0; y <= y1; ++y) grid_[static_cast<size_t>(y) * nx_ + x].push_back(t);
  }
}

MeshLocation TriangleLocator::nearest(const Eigen::Vector3d& p,
                                      const std::vector<int>& candidates) const {
  MeshLocation best;
  best.distance = std::numeric_limits<double>::infinity();
  for (int t : candidates) {
    const Eigen::Vector3d a = m_->nodes.row(m_->triangles(t, 0)).transpose();
    const Eigen::Vector3d b = m_->nodes.row(m_->triangles(t, 1)).transpose();
    const Eigen::Vector3d c = m_->nodes.row(m_->triangles(t, 2)).transpose();
    const Eigen::Vector3d w = nearestPointWeights(p, a, b, c);
    const double d = (w[0] * a + w[1] * b + w[2] * c - p).norm();
    if (d < best.distance) best = MeshLocation{t, w, d};
  }
  return best;
}

MeshLocation TriangleLocator::locate(const Eigen::Vector3d& p) const {
  if (tris_.empty()) return {};
  const int x = static_cast<int>(std::floor((p.x() - lo_.x()) / cell_));
  const int y = static_cast<int>(std::floor((p.y() - lo_.y()) / cell_));
  if (x >= 0 && x < nx_ && y >= 0 && y < ny_) {
    const MeshLocation in = nearest(p, grid_[static_cast<size_t>(y) * nx_ + x]);
    if (in.triangle >= 0 && in.distance <= 1e-9 * cell_) return in;  // inside (or on an edge)
  }
  return nearest(p, tris_);  // outside the quadrant's polygon: the nearest of all its triangles
}

CommonPoints evaluateOnCommonPoints(const ModalModelData& a, const ModalModelData& b, double tol) {
  if (tol <= 0) tol = defaultMatchTol(a, b);
  CommonPoints cp;
  const std::vector<int> m = matchNodes(a, b, tol, cp.max_match_distance);
  const std::vector<int> label = nodeLabels(a);
  std::vector<std::unique_ptr<TriangleLocator>> locators(5);
  Eigen::MatrixXd pb(3 * a.nodes.rows(), b.Phi_nodes.cols());
  for (int i = 0; i < a.nodes.rows(); ++i) {
    const int row = 3 * static_cast<int>(cp.node_a.size());
    if (m[i] >= 0) {
      pb.middleRows(row, 3) = b.Phi_nodes.middleRows(3 * m[i], 3);
      ++cp.matched;
    } else if (label[i] >= 1) {
      auto& loc = locators[label[i]];
      if (!loc) loc = std::make_unique<TriangleLocator>(b, label[i]);
      const MeshLocation at = loc->locate(a.nodes.row(i).transpose());
      if (at.triangle < 0) continue;
      pb.middleRows(row, 3).setZero();
      for (int k = 0; k < 3; ++k)
        pb.middleRows(row, 3) +=
            at.weights[k] * b.Phi_nodes.middleRows(3 * b.triangles(at.triangle, k), 3);
      cp.max_interpolation_distance = std::max(cp.max_interpolation_distance, at.distance);
      ++cp.interpolated;
    } else {
      continue;
    }
    cp.node_a.push_back(i);
  }
  const Eigen::Index P = static_cast<Eigen::Index>(cp.node_a.size());
  cp.phi_b = pb.topRows(3 * P);
  cp.phi_a.resize(3 * P, a.Phi_nodes.cols());
  for (Eigen::Index i = 0; i < P; ++i)
    cp.phi_a.middleRows(3 * i, 3) = a.Phi_nodes.middleRows(3 * cp.node_a[i], 3);
  return cp;
}

std::vector<ModeCluster> clusterModes(const Eigen::VectorXd& f, double rel_tol) {
  std::vector<ModeCluster> out;
  for (Eigen::Index k = 0; k < f.size(); ++k) {
    if (!out.empty() && (f[k] - f[k - 1]) < rel_tol * std::abs(f[k - 1]))
      ++out.back().size;
    else
      out.push_back({static_cast<int>(k), 1});
  }
  return out;
}

Eigen::VectorXd principalCosines(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  const Eigen::MatrixXd qa = orthonormalBasis(a), qb = orthonormalBasis(b);
  if (qa.cols() == 0 || qb.cols() == 0) return Eigen::VectorXd(0);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(qa.transpose() * qb);
  return svd.singularValues().cwiseMin(1.0).cwiseMax(0.0);
}

namespace {

/// Greedy one-to-one pairing of the modes of A and B by decreasing MAC.
void pairModes(ModelComparison& c) {
  const int na = static_cast<int>(c.mac.rows()), nb = static_cast<int>(c.mac.cols());
  std::vector<std::tuple<double, int, int>> all;
  all.reserve(size_t(na) * nb);
  for (int i = 0; i < na; ++i)
    for (int j = 0; j < nb; ++j) all.emplace_back(c.mac(i, j), i, j);
  std::sort(all.begin(), all.end(),
            [](const auto& x, const auto& y) { return std::get<0>(x) > std::get<0>(y); });
  c.pair.assign(na, -1);
  c.pair_mac.assign(na, 0.0);
  std::vector<bool> used(nb, false);
  for (const auto& [v, i, j] : all) {
    if (c.pair[i] >= 0 || used[j]) continue;
    c.pair[i] = j;
    c.pair_mac[i] = v;
    used[j] = true;
  }
}

/// Orthonormal bases of every cluster of \p phi, side by side; \p offset[c] is where cluster c
/// starts and offset.back() the total width.
Eigen::MatrixXd clusterBases(const Eigen::MatrixXd& phi, const std::vector<ModeCluster>& cl,
                             std::vector<int>& offset) {
  std::vector<Eigen::MatrixXd> q;
  offset.assign(1, 0);
  for (const ModeCluster& k : cl) {
    q.push_back(orthonormalBasis(phi.middleCols(k.first, k.size)));
    offset.push_back(offset.back() + static_cast<int>(q.back().cols()));
  }
  Eigen::MatrixXd all(phi.rows(), offset.back());
  for (size_t k = 0; k < q.size(); ++k) all.middleCols(offset[k], q[k].cols()) = q[k];
  return all;
}

/// Clusters of both models paired greedily (sum of squared cosines / larger size), compared by
/// principal angles, and the per-mode partner and subspace MAC.
void pairClusters(const CommonPoints& cp, ModelComparison& c) {
  c.clusters_a = clusterModes(c.f_a, c.cluster_tol);
  c.clusters_b = clusterModes(c.f_b, c.cluster_tol);
  std::vector<int> oa, ob;
  const Eigen::MatrixXd qa = clusterBases(cp.phi_a, c.clusters_a, oa);
  const Eigen::MatrixXd qb = clusterBases(cp.phi_b, c.clusters_b, ob);
  const Eigen::MatrixXd g = qa.transpose() * qb;
  const int ca = static_cast<int>(c.clusters_a.size()), cb = static_cast<int>(c.clusters_b.size());
  std::vector<std::tuple<double, int, int>> all;
  std::vector<std::vector<Eigen::VectorXd>> cosines(ca, std::vector<Eigen::VectorXd>(cb));
  for (int i = 0; i < ca; ++i)
    for (int j = 0; j < cb; ++j) {
      const Eigen::MatrixXd gij = g.block(oa[i], ob[j], oa[i + 1] - oa[i], ob[j + 1] - ob[j]);
      if (gij.size() == 0) continue;
      cosines[i][j] = Eigen::JacobiSVD<Eigen::MatrixXd>(gij).singularValues().cwiseMin(1.0);
      const int larger = std::max(c.clusters_a[i].size, c.clusters_b[j].size);
      all.emplace_back(cosines[i][j].squaredNorm() / larger, i, j);
    }
  std::stable_sort(all.begin(), all.end(),
                   [](const auto& x, const auto& y) { return std::get<0>(x) > std::get<0>(y); });
  c.cluster_pairs.assign(ca, ClusterPair{});
  std::vector<bool> used(cb, false);
  for (const auto& [v, i, j] : all) {
    if (c.cluster_pairs[i].cluster_b >= 0 || used[j] || !(v > 0)) continue;
    c.cluster_pairs[i] = {j, cosines[i][j], cosines[i][j].minCoeff() * cosines[i][j].minCoeff()};
    used[j] = true;
  }
  c.cluster_of_a.assign(c.f_a.size(), -1);
  c.cluster_partner = c.pair;
  c.subspace_mac.assign(c.f_a.size(), NAN);
  for (int i = 0; i < ca; ++i) {
    const ModeCluster& k = c.clusters_a[i];
    const ClusterPair& p = c.cluster_pairs[i];
    for (int m = 0; m < k.size; ++m) {
      c.cluster_of_a[k.first + m] = i;
      if (p.cluster_b < 0) continue;
      const ModeCluster& kb = c.clusters_b[p.cluster_b];
      c.cluster_partner[k.first + m] = kb.first + std::min(m, kb.size - 1);
      c.subspace_mac[k.first + m] = p.subspace_mac;
    }
  }
}

}  // namespace

ModelComparison compareModalModels(const ModalModelData& a, const ModalModelData& b, double tol) {
  CompareOptions o;
  o.match_tol = tol;
  return compareModalModels(a, b, o);
}

ModelComparison compareModalModels(const ModalModelData& a, const ModalModelData& b,
                                   const CompareOptions& options) {
  ModelComparison c;
  const int na = static_cast<int>(a.omega.size()), nb = static_cast<int>(b.omega.size());
  c.f_a = a.omega / (2 * sail::kPi);
  c.f_b = b.omega / (2 * sail::kPi);
  c.mass_a = a.mass;
  c.mass_b = b.mass;
  c.inertia_a = a.inertia;
  c.inertia_b = b.inertia;
  c.cluster_tol = options.cluster_tol;
  const double tol = options.match_tol > 0 ? options.match_tol : defaultMatchTol(a, b);
  const CommonPoints cp = evaluateOnCommonPoints(a, b, tol);
  c.common_nodes = static_cast<int>(cp.node_a.size());
  c.matched_nodes = cp.matched;
  c.interpolated_nodes = cp.interpolated;
  c.max_match_distance = cp.max_match_distance;
  c.max_interpolation_distance = cp.max_interpolation_distance;
  if (c.common_nodes < 3)
    throw sail::InputError("fem_compare: only " + std::to_string(c.common_nodes) +
                           " nodes match within " + sail::formatNumber(tol) +
                           " m (are the models of the same structure, in the same frame?)");
  const Eigen::MatrixXd& Pa = cp.phi_a;
  const Eigen::MatrixXd& Pb = cp.phi_b;
  const Eigen::MatrixXd ab = Pa.transpose() * Pb;
  const Eigen::VectorXd aa = Pa.colwise().squaredNorm().transpose();
  const Eigen::VectorXd bb = Pb.colwise().squaredNorm().transpose();
  c.mac.resize(na, nb);
  for (int i = 0; i < na; ++i)
    for (int j = 0; j < nb; ++j)
      c.mac(i, j) = aa[i] > 0 && bb[j] > 0 ? ab(i, j) * ab(i, j) / (aa[i] * bb[j]) : 0.0;
  pairModes(c);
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
  pairClusters(cp, c);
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
      if (target <= ratio(lo))
        p = lo;
      else if (target >= ratio(hi))
        p = hi;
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
