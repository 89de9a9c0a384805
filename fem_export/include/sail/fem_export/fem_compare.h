#pragma once
/// \file fem_compare.h
/// Comparison of two modal models of the same sail (docs/fem_validation.md): frequencies,
/// the MAC matrix of their nodal mode shapes on common points (A's nodes: matched by position
/// to B's nodes, or, for membrane nodes of meshes that are not nested, B's shapes interpolated
/// in B's triangles), pairing of modes by MAC, clusters of degenerate modes compared as
/// subspaces (principal angles), and the differences of B_hat and Q_hat of paired modes.

#include <Eigen/Core>
#include <vector>

#include "sail/modal_model/modal_model.h"

namespace sail {

/// Relative frequency gap below which neighbouring modes form one cluster (default of
/// CompareOptions::cluster_tol): the C4-symmetric sail's degenerate pairs are equal to the
/// eigen-solver's accuracy (about 1e-10 relative), distinct modes differ by more than 1e-4.
inline constexpr double kDefaultClusterTol = 1e-6;

struct CompareOptions {
  double match_tol = 0;                     ///< [m] node matching distance (0: 1e-4 of the radius)
  double cluster_tol = kDefaultClusterTol;  ///< relative frequency gap inside a cluster
};

/// Consecutive modes [first, first + size) of (near-)equal frequency.
struct ModeCluster {
  int first = 0;
  int size = 1;
};

/// Groups modes of ascending frequencies \p f into clusters: mode k + 1 joins mode k's cluster
/// when (f[k+1] - f[k]) / f[k] < \p rel_tol.
std::vector<ModeCluster> clusterModes(const Eigen::VectorXd& f, double rel_tol);

/// Cosines of the principal angles between the column spaces of \p a and \p b (same rows),
/// descending, min(rank a, rank b) of them: both bases are orthonormalised (SVD; directions
/// below 1e-12 of the largest singular value dropped), then the singular values of Qa^T Qb,
/// clamped to [0, 1].
Eigen::VectorXd principalCosines(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b);

/// Where a point lies in a model's membrane.
struct MeshLocation {
  int triangle = -1;                                  ///< triangle of the model (-1: none)
  Eigen::Vector3d weights = Eigen::Vector3d::Zero();  ///< barycentric, in [0, 1], sum 1
  double distance = 0;  ///< [m] from the point to the triangle (0 inside)
};

/// Point location in the membrane triangles of one quadrant of a model (a bucket grid in the
/// x1-x2 plane of the sail). A point inside a triangle gets its barycentric coordinates; a point
/// outside every triangle (slightly outside the polygonal boundary) the nearest triangle and the
/// barycentric coordinates of the nearest point on it.
class TriangleLocator {
 public:
  TriangleLocator(const ModalModelData& m, int quadrant);
  /// Triangle -1 only when the quadrant has no triangles.
  MeshLocation locate(const Eigen::Vector3d& p) const;

 private:
  MeshLocation nearest(const Eigen::Vector3d& p, const std::vector<int>& candidates) const;
  const ModalModelData* m_;
  std::vector<int> tris_;  // the quadrant's triangles
  Eigen::Vector2d lo_ = Eigen::Vector2d::Zero();
  double cell_ = 1;
  int nx_ = 1, ny_ = 1;
  std::vector<std::vector<int>> grid_;  // per cell: triangles whose bounding box overlaps it
};

/// Both models' mode shapes on the common points (3 rows per point: the translations).
struct CommonPoints {
  Eigen::MatrixXd phi_a, phi_b;           ///< (3 P x N_a), (3 P x N_b)
  std::vector<int> node_a;                ///< per point: A's node
  int matched = 0;                        ///< points where a node of B matched by position
  int interpolated = 0;                   ///< membrane points interpolated in B's triangles
  double max_match_distance = 0;          ///< [m]
  double max_interpolation_distance = 0;  ///< [m] largest distance to B's nearest triangle
};

/// The common points of \p a and \p b: every node of A that a node of B matches by position
/// (within \p match_tol, one-to-one, boom and hub nodes only with boom and hub nodes, membrane
/// nodes only with membrane nodes of the same quadrant), and every other membrane node of A,
/// located in B's triangles of its quadrant (B's shapes interpolated barycentrically there).
CommonPoints evaluateOnCommonPoints(const ModalModelData& a, const ModalModelData& b,
                                    double match_tol);

/// A cluster of A compared with its partner cluster of B as subspaces.
struct ClusterPair {
  int cluster_b = -1;       ///< index into clusters_b (-1: unpaired)
  Eigen::VectorXd cosines;  ///< principal-angle cosines, descending
  double subspace_mac = 0;  ///< smallest squared cosine (1: the same subspace)
};

struct ModelComparison {
  Eigen::VectorXd f_a, f_b;  ///< [Hz]
  Eigen::MatrixXd mac;       ///< (N_a x N_b) modal assurance criterion on the common points
  std::vector<int> pair;     ///< per mode of A: paired mode of B (-1: none)
  std::vector<double> pair_mac;
  std::vector<double> bhat_diff;  ///< |B_hat_a,k - s B_hat_b,j| / max_k |B_hat_a,k| (s: sign)
  std::vector<double> qhat_diff;  ///< same for Q_hat
  int common_nodes = 0;           ///< common points (matched + interpolated)
  int matched_nodes = 0;          ///< nodes of A with a node of B within the tolerance
  int interpolated_nodes = 0;     ///< membrane nodes of A interpolated in B's triangles
  double max_match_distance = 0;  ///< [m]
  double max_interpolation_distance = 0;  ///< [m]
  double mass_a = 0, mass_b = 0;
  Eigen::Matrix3d inertia_a = Eigen::Matrix3d::Zero(), inertia_b = Eigen::Matrix3d::Zero();
  double cluster_tol = kDefaultClusterTol;
  std::vector<ModeCluster> clusters_a, clusters_b;
  std::vector<int> cluster_of_a;           ///< per mode of A: index into clusters_a
  std::vector<ClusterPair> cluster_pairs;  ///< per cluster of A
  /// Per mode of A: the mode of B at the same position in the partner cluster (the last one
  /// if the partner is smaller), or pair[k] if its cluster is unpaired.
  std::vector<int> cluster_partner;
  std::vector<double> subspace_mac;  ///< per mode of A: its cluster's subspace MAC (NaN: none)
};

/// Compares \p a and \p b on their common points (evaluateOnCommonPoints). Modes are paired
/// one-to-one, greedily by decreasing MAC; clusters of each model (clusterModes) are paired
/// one-to-one, greedily by decreasing sum of squared cosines over the larger size, and compared
/// by principal angles. Throws sail::InputError if fewer than 3 points are common. For
/// identical or nested meshes (every node of A matched) the MAC, pairs and B_hat/Q_hat
/// differences are those of matching by position alone.
ModelComparison compareModalModels(const ModalModelData& a, const ModalModelData& b,
                                   const CompareOptions& options);
/// compareModalModels with \p match_tol [m] (0: 1e-4 of the larger model radius).
ModelComparison compareModalModels(const ModalModelData& a, const ModalModelData& b,
                                   double match_tol = 0);

/// Richardson extrapolation of a sequence f(h_i) = f0 + C h_i^p at mesh sizes \p h
/// (descending, 2 or 3 values): with 3 values p is solved for (clamped to [0.25, 4]); with 2,
/// p = \p p_default. Returns f0; \p p_out receives p.
double richardsonExtrapolate(const std::vector<double>& h, const std::vector<double>& f,
                             double p_default, double* p_out = nullptr);

}  // namespace sail
