#pragma once
/// \file min_time_transfer.h
/// The planar minimum-time transfer of an ideal flat sail between two circular heliocentric
/// orbits (H. J. Kelley 1962; A. E. Bryson, Dynamic Optimization, 1999), solved by indirect
/// shooting on the costates of Pontryagin's principle (docs/mission.md).
///
/// State in polar coordinates, canonical units (mu = 1, 1 AU, sqrt(AU^3/mu)):
///   r' = u,  u' = v^2/r - 1/r^2 + A cos^3(a)/r^2,  v' = -u v/r + A cos^2(a) sin(a)/r^2,
///   theta' = v/r,
/// with A the characteristic acceleration and a the cone angle (sail normal from the Sun
/// line, positive towards the direction of motion). Start on the circular orbit r0, end on the
/// circular orbit rf (r = rf, u = 0, v = 1/sqrt(rf)), theta free, time free.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace sail::mission {

/// A circle-to-circle coplanar transfer.
struct PlanarTransferProblem {
  double sail_accel = 0.17;  ///< characteristic acceleration at 1 AU [mu/AU^2], (0, 10]
  double r0 = 1.0;           ///< radius of the departure orbit [AU], (0.05, 100]
  double rf = 1.5237;        ///< radius of the arrival orbit [AU], (0.05, 100], != r0
};

/// Numerical settings of the solver.
struct TransferSolverOptions {
  int steps = 4000;           ///< RK4 steps over the transfer in the shooting, >= 100
  int profile_samples = 400;  ///< rows of the profile table, >= 2
  double tolerance = 1e-11;   ///< terminal residual (2-norm, canonical units) to reach
  int max_newton_iterations = 60;
};

/// One row of the optimal profile.
struct TransferSample {
  double t;      ///< canonical time since departure
  double r;      ///< radius [AU]
  double u;      ///< radial velocity [canonical]
  double v;      ///< transverse velocity [canonical]
  double theta;  ///< polar angle travelled [rad]
  double cone;   ///< cone angle [rad], in [-pi/2, pi/2]
};

/// The solved transfer.
struct PlanarTransferSolution {
  double time_of_flight = 0;          ///< [canonical]
  double transfer_angle = 0;          ///< theta(tf) - theta(0) [rad]
  Eigen::Vector3d costates0;          ///< lambda_r, lambda_u, lambda_v at departure (H = 0 scale)
  double terminal_residual = 0;       ///< 2-norm of (r - rf, u, v - vf) at tf
  double hamiltonian_spread = 0;      ///< max |1 + lambda . f| along the transfer (0 in theory)
  double step_refinement_change = 0;  ///< |tf(2 steps) - tf(steps)| / tf: the RK4 error
  int newton_iterations = 0;
  std::vector<TransferSample> profile;
};

/// The cone angle in [-pi/2, pi/2] that minimises lambda_u cos^3 a + lambda_v cos^2 a sin a
/// (Pontryagin's minimum condition; with lambda = -(u, v) it is the locally optimal law that
/// maximises the rate of the orbit's energy). Closed form: tan a is the root of
/// 2 lambda_v t^2 + 3 lambda_u t - lambda_v = 0 that gives the smaller value, or a = +-pi/2
/// (no thrust) when that is smaller.
double optimalConeAngle(double lambda_u, double lambda_v);

/// Solves \p p. Throws sail::InputError for a problem outside the ranges above (naming the
/// field, its value and the range) and sail::NumericalError when the shooting does not
/// converge (naming the residual reached).
PlanarTransferSolution solveMinTimeTransfer(const PlanarTransferProblem& p,
                                            const TransferSolverOptions& o = {});

/// The profile as CSV text (header time_s,time_days,r_AU,radial_velocity_km_s,
/// transverse_velocity_km_s,theta_deg,cone_deg; no comment lines): the table a cone-angle
/// steering law reads.
std::string transferProfileCsv(const PlanarTransferSolution& s);

}  // namespace sail::mission
