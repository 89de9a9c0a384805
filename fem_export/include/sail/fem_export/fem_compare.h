#pragma once
/// \file fem_compare.h
/// Comparison of two modal models of the same sail (docs/fem_validation.md): frequencies,
/// the MAC matrix of their nodal mode shapes on the nodes they share (matched by position),
/// pairing of modes by MAC, and the differences of B_hat and Q_hat of paired modes.

#include <Eigen/Core>
#include <vector>

#include "sail/modal_model/modal_model.h"

namespace sail {

/// [-] relative frequency difference below which consecutive modes of A form a group.
inline constexpr double kDegenerateFrequencyTol = 1e-5;

struct ModelComparison {
  Eigen::VectorXd f_a, f_b;  ///< [Hz]
  Eigen::MatrixXd mac;       ///< (N_a x N_b) modal assurance criterion on the common nodes
  std::vector<int> pair;     ///< per mode of A: paired mode of B (-1: none)
  std::vector<double> pair_mac;
  std::vector<double> bhat_diff;  ///< |B_hat_a,k - s B_hat_b,j| / max_k |B_hat_a,k| (s: sign)
  std::vector<double> qhat_diff;  ///< same for Q_hat
  /// Degenerate groups: consecutive modes of A whose frequencies agree to
  /// kDegenerateFrequencyTol (e.g. the pairs of a C4-symmetric sail, which each solver turns
  /// arbitrarily inside their plane). Per mode of A: the first mode of its group and the
  /// group's subspace MAC, (1 / n) sum over the group's modes i and their paired modes j of
  /// MAC(i, j) (1 when B's paired modes span the same subspace; a single mode: its MAC).
  std::vector<int> group_first;
  std::vector<double> group_mac;
  int common_nodes = 0;           ///< nodes of A with a node of B within the tolerance
  double max_match_distance = 0;  ///< [m]
  double mass_a = 0, mass_b = 0;
  Eigen::Matrix3d inertia_a = Eigen::Matrix3d::Zero(), inertia_b = Eigen::Matrix3d::Zero();
};

/// Compares \p a and \p b. Nodes match when closer than \p match_tol [m] (0: 1e-4 of the
/// larger model radius). Pairing is greedy by decreasing MAC, one-to-one. Throws
/// std::invalid_argument if fewer than 3 nodes match.
ModelComparison compareModalModels(const ModalModelData& a, const ModalModelData& b,
                                   double match_tol = 0);

/// Richardson extrapolation of a sequence f(h_i) = f0 + C h_i^p at mesh sizes \p h
/// (descending, 2 or 3 values): with 3 values p is solved for (clamped to [0.25, 4]); with 2,
/// p = \p p_default. Returns f0; \p p_out receives p.
double richardsonExtrapolate(const std::vector<double>& h, const std::vector<double>& f,
                             double p_default, double* p_out = nullptr);

}  // namespace sail
