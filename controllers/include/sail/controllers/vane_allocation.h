#pragma once
/// \file vane_allocation.h
/// Vane control allocation (paper Eq. 4, docs/theory.md section 7): per vane, the angles
/// (alpha1, alpha2) in [-pi/2, pi/2]^2 that minimise w1 (f2c - f2)^2 + w2 (f3c - f3)^2 for the
/// ideal double-sided reflector f_K = -2 P A_v (s_K.n)|s_K.n| n,
/// n = (sin a2, -sin a1 cos a2, cos a1 cos a2) (calcIdealVaneForce_K and calcVaneNormal_K of the
/// geometry core, sail/geometry/optics.h and frames.h). No Simbody dependency.
///
/// \par Algorithm
/// (0) Closed form (VaneAllocationOptions::closedForm, the usual path, no NLopt and no heap
/// allocation): the lateral forces one vane can make form a convex set whose support function
/// is known in closed form, so a demand beyond it (a saturated vane) has a unique optimum on
/// its boundary, found by a bracketed 1-D root search over the boundary's normal direction and
/// accepted only with a certificate of global optimality (docs/theory.md section 7); a
/// demand inside it is met by Newton's method from the previous angles. Otherwise:
/// (1) Local: NLopt gradient method (LD_SLSQP by default, analytic gradient) warm-started
/// from the previous angles; if it stops on the seam alpha1 = +-pi/2 it is restarted from the
/// mirrored point (-+pi/2, -alpha2), which has the same normal up to sign and so the same force.
/// (2) A coarse grid over the box (normals precomputed, so it costs a few hundred flops) gives
/// a cheap upper bound of the global minimum; if the local result is worse than it, the
/// fallback polishes the best few grid points locally (and optionally runs GN_DIRECT_L then a
/// polish). (3) Among the candidates whose cost is within a small tolerance of the best, the
/// one nearest (Euclidean, in angle space) to the previous angles wins, so that vanes never flip
/// between equivalent optima. The allocation never fails: it always returns the achieved
/// forces and the residual (vanes saturate at 2 P A_v = 1.026 mN for the paper's vane).

#include <Eigen/Core>
#include <memory>
#include <string>

#include "sail/geometry/constants.h"
#include "sail/geometry/lateral.h"
#include "sail/geometry/optics.h"
#include "sail/geometry/vane_health.h"

namespace sail {

/// Options of the vane allocation.
struct VaneAllocationOptions {
  double pressure = kSolarPressure1AU;  ///< [Pa] solar pressure P
  double vaneArea = kPaperVaneArea;     ///< [m^2] vane area A_v
  double w1 = 0.5;                      ///< [-] weight of the f2 error (Eq. 4), in [0, 1]
  double w2 = 0.5;                      ///< [-] weight of the f3 error (Eq. 4), in [0, 1]
  /// Local method: "slsqp" (NLopt LD_SLSQP), "mma" (LD_MMA) or "lbfgs" (LD_LBFGS).
  std::string localAlgorithm = "slsqp";
  int localMaxEvaluations = 100;  ///< [-] per local run
  int gridSize = 13;              ///< [-] coarse grid points per angle (>= 3), edges included
  int fallbackStarts = 4;         ///< [-] best grid minima considered by the fallback (>= 1)
  /// [-] a grid minimum away from the candidates found so far is polished when its cost is
  /// below the best candidate's plus this fraction of (2 P A_v)^2 (grid values overestimate
  /// the minimum of their basin by up to about this much at 15 degree spacing).
  double gridMargin = 0.02;
  int plateauStarts = 6;           ///< [-] restarts around a zero-force plateau (see .cpp)
  bool useDirect = false;          ///< also run GN_DIRECT_L (then a polish) in the fallback
  int directMaxEvaluations = 300;  ///< [-] GN_DIRECT_L budget
  /// [-] candidates with cost within this fraction of (2 P A_v)^2 of the best are "equal"
  /// and the one nearest the previous angles is taken.
  double nearEqualTolerance = 1e-8;
  /// [-] hysteresis against basin switches: candidates whose cost is within this fraction of
  /// the best cost (on top of nearEqualTolerance) also count as equal, so the nearest one is
  /// kept unless another basin is better by more than this. 0 (default): always the optimum.
  double switchHysteresis = 0.0;
  /// Solve in closed form first (vane_allocation.cpp): the held angles if they meet the
  /// demand; for a demand beyond the vane's force set, the optimum on the set's boundary from
  /// the closed-form support function, accepted only with a certificate that its cost is
  /// within 1e-13 (2 P A_v)^2 of the global minimum (the lateral force set is convex); for a
  /// reachable demand, Newton's method from the previous angles. When none of these succeeds
  /// (or with switchHysteresis > 0) the NLopt algorithm below runs. false: always NLopt.
  bool closedForm = true;
  /// [rad/s] vane slew-rate limit on each angle; 0 = off (paper: off).
  double slewRateLimit = 0;
  /// [s] time constant of a first-order lag between command and vane angle; 0 = off.
  double lagTimeConstant = 0;

  /// Throws sail::InputError naming the option, its value and the valid range.
  void validate() const;
};

/// Result for one vane.
struct VaneSolution {
  Eigen::Vector2d alpha = Eigen::Vector2d::Zero();     ///< [rad] (alpha1, alpha2)
  Eigen::Vector3d f_K = Eigen::Vector3d::Zero();       ///< [N] achieved force in K_i
  Eigen::Vector2d lateral = Eigen::Vector2d::Zero();   ///< [N] achieved (f2, f3)
  Eigen::Vector2d residual = Eigen::Vector2d::Zero();  ///< [N] commanded - achieved (f2, f3)
  double cost = 0;                                     ///< [N^2] Eq. 4 cost at alpha
  int evaluations = 0;                                 ///< objective evaluations used
  bool usedFallback = false;                           ///< the global fallback ran
  bool closedForm = false;  ///< solved in closed form (VaneAllocationOptions::closedForm)
};

/// Result for the four vanes.
struct AllocationResult {
  Eigen::Matrix<double, 8, 1> alpha = Eigen::Matrix<double, 8, 1>::Zero();       ///< [rad]
  Eigen::Matrix<double, 8, 1> zCommanded = Eigen::Matrix<double, 8, 1>::Zero();  ///< [N]
  /// [N] the demand each vane was allocated: zCommanded, or with faults the reallocated one
  /// (reallocateTorque); residual = zAllocated - zAchieved.
  Eigen::Matrix<double, 8, 1> zAllocated = Eigen::Matrix<double, 8, 1>::Zero();
  Eigen::Matrix<double, 8, 1> zAchieved = Eigen::Matrix<double, 8, 1>::Zero();  ///< [N]
  Eigen::Matrix<double, 8, 1> residual = Eigen::Matrix<double, 8, 1>::Zero();   ///< [N]
  Eigen::Matrix<double, 12, 1> f_K = Eigen::Matrix<double, 12, 1>::Zero();      ///< [N] all comps
  double cost = 0;          ///< [N^2] sum of the four Eq. 4 costs
  int evaluations = 0;      ///< objective evaluations, all vanes
  int fallbacks = 0;        ///< vanes that needed the global fallback
  int closedFormVanes = 0;  ///< vanes solved in closed form (no NLopt)
};

/// Eq. 4 for one vane. Keeps NLopt objects and the coarse grid; not thread-safe (use one per
/// thread).
class VaneAllocator {
 public:
  /// Throws sail::InputError for invalid options.
  explicit VaneAllocator(const VaneAllocationOptions& options = {});
  ~VaneAllocator();
  VaneAllocator(VaneAllocator&&) noexcept;
  VaneAllocator& operator=(VaneAllocator&&) noexcept;

  /// Best angles for the Sun unit vector \p s_K (in the vane's K frame, any direction, also
  /// behind the vane) and the commanded lateral force \p f_c = (f2c, f3c) [N], warm-started
  /// from \p alphaPrev [rad]. Slew limit and lag are NOT applied here (see Allocator).
  VaneSolution solve(const Eigen::Vector3d& s_K, const Eigen::Vector2d& f_c,
                     const Eigen::Vector2d& alphaPrev);
  /// The same without a previous solution: grid, then polish (cold start).
  VaneSolution solveCold(const Eigen::Vector3d& s_K, const Eigen::Vector2d& f_c);

  /// Eq. 4 cost [N^2] at \p alpha.
  double calcCost(const Eigen::Vector3d& s_K, const Eigen::Vector2d& f_c,
                  const Eigen::Vector2d& alpha) const;

  const VaneAllocationOptions& getOptions() const;
  /// [N] largest force of one vane, 2 P A_v.
  double getMaxForce() const;

  class Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// What the allocation knows of the vanes' faults (docs/controllers.md "Faults").
struct AllocationFaults {
  VaneHealthSet health = allVanesHealthy();  ///< per vane
  /// [m] lateral B_Theta (torque about the CM per unit z), to move the torque the faulty vanes
  /// do not make onto the healthy ones (reallocateTorque).
  Matrix3x8 B_Theta = Matrix3x8::Zero();
};

/// Reallocation over the healthy vanes: the demand z' with the faulty vanes' entries equal to
/// what they make (\p zFaulty: zero for a lost vane, the force at the frozen angles for a stuck
/// one, the best of a vane with one free axis) and the healthy entries changed as little as
/// possible (least squares) so that the torque B_Theta z' equals that of the law's \p zCommanded:
/// z'_H = z_H + B_H^+ B_Theta (z - z_F'), B_H the healthy columns, ^+ the pseudo-inverse (so a
/// torque the healthy vanes cannot make is met in the least-squares sense). Three healthy vanes
/// have six inputs for three torques: any torque is reachable. All healthy: \p zCommanded.
Eigen::Matrix<double, 8, 1> reallocateTorque(const Matrix3x8& B_Theta,
                                             const Eigen::Matrix<double, 8, 1>& zCommanded,
                                             const Eigen::Matrix<double, 8, 1>& zFaulty,
                                             const VaneHealthSet& health);

/// Eq. 4 for a vane with one angle frozen: the free angle (the other of \p frozenAxis, 0 =
/// alpha1, 1 = alpha2) in [-pi/2, pi/2] minimising the cost for Sun \p s_K and demand \p f_c,
/// the frozen one kept at \p alphaPrev's: a 1-degree grid, then golden-section search in the
/// bracket of each of its 3 best discrete minima; among near-equal optima the one nearest
/// \p alphaPrev. The reduced force set of such a vane is a curve, not convex: hence the grid.
VaneSolution solveOneAxis(const VaneAllocationOptions& options, const Eigen::Vector3d& s_K,
                          const Eigen::Vector2d& f_c, const Eigen::Vector2d& alphaPrev,
                          int frozenAxis);

/// The four-vane allocation z -> alpha (Eq. 4, 5) with optional slew limit and lag.
class Allocator {
 public:
  explicit Allocator(const VaneAllocationOptions& options = {});

  /// Angles for the Sun unit vector \p s_B (body frame) and commanded \p zCommanded [N], from
  /// the previous angles \p alphaPrev [rad]; \p dt [s] is the time since the previous
  /// command, used only by the slew limit and the lag. The returned forces are those of the
  /// returned (possibly rate-limited) angles. With \p faults (not all healthy): a lost vane
  /// keeps its angles and makes no force, a stuck vane keeps \p alphaPrev's angles (the frozen
  /// ones), a vane with one axis stuck moves the other (solveOneAxis, for the law's demand);
  /// then the healthy vanes are allocated the reallocated demand (reallocateTorque).
  AllocationResult allocate(const Eigen::Vector3d& s_B,
                            const Eigen::Matrix<double, 8, 1>& zCommanded,
                            const Eigen::Matrix<double, 8, 1>& alphaPrev, double dt = 0,
                            const AllocationFaults* faults = nullptr);

  const VaneAllocationOptions& getOptions() const { return options_; }

 private:
  // Angles, forces and cost of one vane after its slew limit and lag.
  void finishVane(int i, const Eigen::Vector3d& s_K, const Eigen::Vector2d& fc,
                  const Eigen::Vector2d& prev, double dt, VaneSolution sol, VaneHealth health,
                  AllocationResult& r) const;
  VaneAllocationOptions options_;
  VaneAllocator vane_;
};

}  // namespace sail
