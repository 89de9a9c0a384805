#pragma once
/// \file fem_convergence.h
/// Mesh-convergence study of the built-in model (fem_export --convergence;
/// docs/fem_validation.md). Straight-edged sails (membrane.divisions n): n, 2n (and 3n)
/// divisions at a fixed corner-force scale c. Scalloped sails (membrane.element_size h): h, h/2
/// (and h/4); their pre-stress is an imposed uniform stress, so nothing is held fixed. Every
/// mode of the base mesh is compared with the finer meshes on common points (compareModalModels:
/// clusters of degenerate modes as subspaces), each paired frequency is extrapolated
/// (Richardson), and each mode gets a verdict (converged or not), ranked by how much the
/// controllers see it.

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "sail/fem_export/fem_compare.h"
#include "sail/fem_export/fem_modal.h"
#include "sail/fem_export/sail_description.h"

namespace sail {

/// The verdict rule's constants (docs/fem_validation.md, "A verdict per mode").
inline constexpr double kConvergenceTol = 0.01;     ///< last change and error bound: 1 %
inline constexpr double kMinPairSubspaceMac = 0.9;  ///< same shapes on every level
inline constexpr double kMinPlausibleOrder = 0.8;   ///< observed order p accepted in
inline constexpr double kMaxPlausibleOrder = 3.0;   ///< [kMinPlausibleOrder, kMaxPlausibleOrder]
inline constexpr double kMaxRigidFrequencyRatio = 1e-3;  ///< rigid / first elastic frequency

struct ConvergenceStudy {
  bool scalloped = false;              ///< mesh family: false straight (divisions), true scalloped
  double c = 0;                        ///< [N/m] straight: corner-force scale held fixed
  std::vector<double> mesh_parameter;  ///< divisions n, 2n[, 3n] or element size h, h/2[, h/4] [m]
  std::vector<double> h;               ///< relative mesh size per level: 1, 1/2, 1/3 or 1, 1/2, 1/4
  std::vector<Eigen::VectorXd> f;      ///< [Hz] per level: frequency paired with base mode k
                                       ///< (its position in the partner cluster; NaN if unpaired)
  std::vector<Eigen::VectorXd> mac;    ///< per level: subspace MAC of base mode k's cluster
                                       ///< against that level (1 for the base)
  Eigen::VectorXd f_extrapolated;      ///< [Hz] Richardson limit per base mode
  Eigen::VectorXd order;               ///< fitted order p per base mode (NaN with two levels)
  Eigen::VectorXd relative_change;     ///< (f_L - f_{L-1}) / f_{L-1} of the last two levels
  Eigen::VectorXd extrapolated_error;  ///< |f_L - f_extrapolated| / f_extrapolated
  std::vector<int> unconverged;        ///< base modes whose last change exceeds tol
  double tol = kConvergenceTol;
  double cluster_tol = kDefaultClusterTol;
  std::vector<ModeCluster> clusters;  ///< of the base model

  // --- checks --------------------------------------------------------------------------
  std::vector<double> rigid_ratio;      ///< per level: max of the six rigid frequencies / f_1
  double shift = 0, shift_other = 0;    ///< [rad^2/s^2] base shift and the one it is checked with
  double shift_max_frequency_diff = 0;  ///< max_k |f_k(shift) - f_k(other)| / f_k
  double shift_min_subspace_mac = 0;    ///< min over modes of the clusters' subspace MAC

  // --- verdict (docs/fem_validation.md, "A verdict per mode") ---------------------------
  Eigen::VectorXd input_participation;   ///< per mode: cluster RMS of ||B_hat_k|| / max
  Eigen::VectorXd output_participation;  ///< per mode: cluster RMS of ||measured rows|| / max
  std::vector<int> rank;                 ///< per mode: 1 = seen most by the controllers
  Eigen::VectorXi converged;             ///< per mode: 1 converged, 0 not
  std::vector<std::string> why_not;      ///< per mode: what failed ("" if converged)
  ModalModelData base;                   ///< the base-level model (written by --out)
};

/// Runs the study for the lowest \p modes elastic modes of \p sail on \p levels meshes (2 or
/// 3), with ExportOptions \p options (modes, selection and static correction overridden: count
/// selection, no correction). Finer meshes export \p modes + 20 modes, so that reordered ones
/// still pair. \p cluster_tol: see compareModalModels.
ConvergenceStudy runConvergenceStudy(SailDescription sail, int modes, int levels,
                                     const ExportOptions& options, double tol = kConvergenceTol,
                                     const std::function<void(const std::string&)>& log = {},
                                     double cluster_tol = kDefaultClusterTol);

/// Participation of each mode of \p d in the vane inputs (||B_hat_k|| over the 12 vane force
/// columns) and in the outputs the controllers measure (the 8 lateral tip-velocity rows
/// B_hat_l,k, which the attitude and rate sensors see through R too, and the hub velocity
/// S_U,k of av1), each the RMS over the mode's cluster and divided by its largest value.
void calcModeParticipation(const ModalModelData& d, const std::vector<ModeCluster>& clusters,
                           Eigen::VectorXd& input, Eigen::VectorXd& output);

/// The study's verdict as the model file's optional /convergence group.
ModeConvergence toModeConvergence(const ConvergenceStudy& s);

/// The study as text: the checks, the table of frequencies per level (with each mode's
/// cluster subspace MAC), the warning of modes that change by more than tol, and the verdict
/// table ranked by participation.
std::string formatConvergenceStudy(const ConvergenceStudy& s);

}  // namespace sail
