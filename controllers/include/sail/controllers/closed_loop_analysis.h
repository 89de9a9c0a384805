#pragma once
/// \file closed_loop_analysis.h
/// Linear closed-loop analysis of the three collocated controllers (paper Eq. 22, 26, 32;
/// docs/theory.md section 7): M x'' + D x' + K x = 0 with no saturation, in the unconstrained modal
/// coordinates x = [U-hat (3), Theta-hat (3), eta (N)] and, for the Eq. 28 discussion, in the
/// paper's hub coordinates q = [U_hub, Theta_hub, eta] with U_hub = U-hat + S_U eta and
/// Theta_hub = Theta-hat + S_Theta eta (x = T q, M_q = T^T M T, likewise D and K).
///
/// \par Theory
/// With the measurements linearised about q_d = q (2 eps_e ~ Theta-hat) every law is
/// z = -K_p x - K_d x' with K_p = R^T k R B^T (all three, since R B_U^T = 0), and
/// K_d = R^T k' R B^T (attitude), k_v (B - E)^T with E = [B_U; 0; S_U^T B_U] (av1, hub
/// velocity subtracted, Eq. 24) or E = [B_U; 0; 0] (av2 with the exact trajectory velocity,
/// Eq. 36). Then D = B K_d + diag(0, 0, 2 zeta omega), K = diag(0, 0, omega^2) + B K_p, and the
/// Eq. 28 split of the controller damping B k_v (B - E)^T is
/// P = k_v (B - E/2)(B - E/2)^T (PSD), N = -k_v/4 E E^T (NSD), S = k_v/2 (E B^T - B E^T) (skew).

#include <Eigen/Core>
#include <complex>
#include <string>
#include <vector>

#include "sail/controllers/control.h"

namespace sail {

/// Second-order closed-loop matrices (same coordinates for all three).
struct SecondOrderSystem {
  Eigen::MatrixXd M;  ///< mass [kg, kg m^2, 1]
  Eigen::MatrixXd D;  ///< damping (structural + controller)
  Eigen::MatrixXd K;  ///< stiffness (structural + controller)
};

/// Linear output feedback z = -Kp x - Kd x' of a law in modal coordinates (8 x (6+N)).
struct LinearFeedback {
  Eigen::MatrixXd Kp;  ///< [N/m, N/rad, N kg^-1/2] position feedback
  Eigen::MatrixXd Kd;  ///< [N s/m, ...] velocity feedback
};

/// The Eq. 28 split of a controller damping matrix Dc = P + N + S.
struct DampingSplit {
  Eigen::MatrixXd P;           ///< symmetric positive semi-definite part
  Eigen::MatrixXd N;           ///< symmetric negative semi-definite trajectory term
  Eigen::MatrixXd S;           ///< skew-symmetric coupling
  double reassemblyError = 0;  ///< max |P + N + S - Dc| / max |Dc|
  double P_minEig = 0;         ///< smallest eigenvalue of P
  double N_maxEig = 0;         ///< largest eigenvalue of N
  double S_symmetryError = 0;  ///< max |S + S^T| / max |Dc|
};

/// Results of analyzeClosedLoop(); the JSON keys of sail_analyze in brackets.
struct ClosedLoopAnalysis {
  ControllerType controller = ControllerType::Attitude;
  int modes = 0;
  Gains gains;
  double kV = 0;                                ///< [N s/m] k_v used
  SecondOrderSystem modal;                      ///< x = [U-hat, Theta-hat, eta]
  SecondOrderSystem hub;                        ///< q = [U_hub, Theta_hub, eta]
  Eigen::VectorXcd eigenvalues;                 ///< [1/s] all 2(6+N)
  Eigen::VectorXcd eigenvaluesAttitudeElastic;  ///< of the (Theta-hat, eta) subsystem
  Eigen::VectorXcd eigenvaluesTrajectory;       ///< of the U-hat subsystem
  double maxRealAll = 0;                        ///< [1/s]
  double maxRealAttitudeElastic = 0;            ///< [1/s] (max_real_attitude_elastic)
  double maxRealTrajectory = 0;                 ///< [1/s] (max_real_trajectory)
  /// max |entry| of the blocks through which U-hat, U-hat' feed back into the attitude and
  /// elastic rows (0: the trajectory is driven without feedback, Eq. 32-34).
  double trajectoryFeedbackNorm = 0;
  double dampingSymMinEig = 0;     ///< (damping_sym_min_eig) over (Theta-hat, eta)
  double dampingSymMaxEig = 0;     ///< (damping_sym_max_eig) over (Theta-hat, eta)
  double stiffnessSymMinEig = 0;   ///< (stiffness_sym_min_eig) over (Theta-hat, eta)
  double stiffnessSymMaxEig = 0;   ///< over (Theta-hat, eta)
  double dampingSymMinEigAll = 0;  ///< (damping_sym_min_eig_all) over all coordinates
  double dampingSkewNorm = 0;      ///< max |D - D^T| / 2 over (Theta-hat, eta)
  /// The same symmetric-part ranges in hub coordinates.
  double hubDampingSymMinEig = 0, hubDampingSymMaxEig = 0, hubDampingSymMinEigAll = 0;
  DampingSplit splitModal;  ///< Eq. 28 split in modal coordinates
  DampingSplit splitHub;    ///< Eq. 28 split in hub coordinates (paper form)
};

/// The coordinate change x = T q from hub to modal coordinates ((6+N) square).
Eigen::MatrixXd calcHubToModalTransform(const ControlModel& model);

/// The analytic linear feedback of each law (see the Theory paragraph).
LinearFeedback calcLinearFeedback(ControllerType type, const ControlModel& model,
                                  const Gains& gains);

/// The same by probing the implemented laws (calcMeasurements + calcControlLaw) with unit
/// velocities and central differences of small positions (step \p h), so the analysis can be
/// checked against the code that runs in the simulation.
LinearFeedback probeLinearFeedback(ControllerType type, const ControlModel& model,
                                   const Gains& gains, double h = 1e-6);

/// Closed-loop M, D, K in modal coordinates (Eq. 22, 26, 32).
SecondOrderSystem assembleClosedLoop(ControllerType type, const ControlModel& model,
                                     const Gains& gains);

/// Eq. 28 split of the controller damping of \p type in modal (hub = false) or hub
/// coordinates. For the attitude law E = 0 (the damping is already symmetric PSD).
DampingSplit splitControllerDamping(ControllerType type, const ControlModel& model,
                                    const Gains& gains, bool hubCoordinates);

/// Full analysis: eigenvalues, subsystem spectra, symmetric-part ranges, Eq. 28 splits.
/// Throws sail::InputError for an invalid model or gains.
ClosedLoopAnalysis analyzeClosedLoop(ControllerType type, const ControlModel& model,
                                     const Gains& gains = {});

/// The eigenvalues sorted by real part, then imaginary part, descending (the order of the
/// reports below).
std::vector<std::complex<double>> sortedByRealPart(const Eigen::VectorXcd& eigenvalues);

/// The report of `sail_analyze --json` (and of Python's sailsim.analyze) as JSON text:
/// controller, modes, \p modelName, the gains used, every figure of \p r, the Eq. 28 splits
/// and, if \p withEigenvalues, the eigenvalues as [re, im] pairs in sortedByRealPart order.
std::string closedLoopReportJson(ControllerType type, const Gains& gains,
                                 const ClosedLoopAnalysis& r, const std::string& modelName,
                                 bool withEigenvalues);

/// Eigenvalues [1/s] of M s^2 + D s + K via the first-order companion form.
Eigen::VectorXcd calcQuadraticEigenvalues(const Eigen::MatrixXd& M, const Eigen::MatrixXd& D,
                                          const Eigen::MatrixXd& K);

}  // namespace sail
