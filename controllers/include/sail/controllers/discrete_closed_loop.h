#pragma once
/// \file discrete_closed_loop.h
/// The exact discrete-time (sampled) closed loop of the three collocated controllers
/// (docs/theory.md section 11): the rigid body and the modal plant discretised for a held input
/// (zero-order hold, the matrix exponential of the augmented matrix), the controllers' update
/// at each sample (sample-and-hold at control.rate_hz, no computation delay: the vanes take the
/// new angles at the sample), the memory of av2's trajectory-velocity estimator (Eq. 36-38,
/// as TrajectoryVelocityEstimator::update discretises it), and the allocation linearised at the
/// operating point (vane forces per unit commanded lateral force). From it: the z-plane
/// eigenvalues, the lowest stable control rate, and the gain and phase margins of each loop
/// broken at a vane force input, with the loop's frequency response (Bode, Nyquist).
///
/// \par Loop states
/// s = [Theta-hat (3), eta (N), Theta-hat' (3), eta' (N)] and, with the estimator, also
/// [U-hat' (3), U1 (3), U2 (3), u_prev (8)]. U-hat (and U-hat' without the estimator) feed
/// nothing back (R B_U^T = 0, the av laws subtract B_U^T U-hat'), so they are left out: their
/// eigenvalues are z = 1 (free translation) at every rate, as s = 0 in the continuous analysis.
/// One sample: s_{k+1} = F s_k + H u_k with the applied lateral force u_k (8) held over the
/// interval, and the controller's output z_k = Kz s_k; closed: u = z, Ad = F + H Kz.

#include <Eigen/Core>
#include <complex>
#include <functional>
#include <limits>
#include <vector>

#include "sail/controllers/closed_loop_analysis.h"
#include "sail/controllers/control.h"
#include "sail/controllers/vane_allocation.h"

namespace sail {

class ModalModel;

/// Phi = e^{A T} and Gamma = (integral_0^T e^{A s} ds) B of x' = A x + B u with u held over T.
struct ZohDiscretization {
  Eigen::MatrixXd Phi;
  Eigen::MatrixXd Gamma;
};

/// ZOH discretisation from the matrix exponential of the augmented matrix [[A, B], [0, 0]] T
/// (Eigen's MatrixFunctions). Throws sail::InputError for T <= 0 or mismatched shapes.
ZohDiscretization discretizeZoh(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double T);

/// Options of the discrete loop.
struct DiscreteLoopOptions {
  double rateHz = 10.0;    ///< [Hz] control.rate_hz (> 0)
  bool estimator = false;  ///< av2 uses the Eq. 36-38 estimate (scenario key estimator.enabled)
  EstimatorOptions estimatorOptions;
  /// ((6+N) x 8) generalized forces [U-hat, Theta-hat, eta] per unit commanded lateral force:
  /// the allocation linearised at the operating point (calcLinearisedForceInput). Empty: the
  /// model's lateral B (an allocation that achieves the demand and nothing else).
  Eigen::MatrixXd forceInput;
};

/// The sampled loop in the loop states (see the file comment).
struct DiscreteLoop {
  double period = 0;   ///< [s] T = 1 / rate
  Eigen::MatrixXd F;   ///< plant and memory over one sample, loop open at all 8 inputs
  Eigen::MatrixXd H;   ///< per unit applied lateral force u (8 columns) [N]
  Eigen::MatrixXd Kz;  ///< controller output z_k = Kz s_k (8 rows)
  Eigen::MatrixXd Ad;  ///< closed loop F + H Kz
};

/// Builds the loop. Throws sail::InputError for invalid inputs (the estimator with a law other
/// than av2 included).
DiscreteLoop buildDiscreteLoop(ControllerType type, const ControlModel& model, const Gains& gains,
                               const DiscreteLoopOptions& options);

/// Margins of one loop broken at vane force input \p channel (0..7), the other seven closed.
/// L = -(transfer from the broken input to the controller's output of that channel); the
/// closed loop is 1 + L = 0. Infinite margins (no crossing) are +inf.
struct LoopMargins {
  int channel = 0;
  /// [dB] 20 log10(1/|L|) at the phase crossing (L real negative) nearest |L| = 1 with
  /// |L| < 1: how much the loop gain may grow (upper gain margin).
  double gainMarginDb = std::numeric_limits<double>::infinity();
  double gainMarginFrequencyHz = std::numeric_limits<double>::quiet_NaN();  ///< [Hz]
  /// [dB] <= 0: how much the loop gain may shrink (phase crossings with |L| > 1), -inf if none.
  double lowerGainMarginDb = -std::numeric_limits<double>::infinity();
  /// [deg] 180 + arg L at the gain crossing (|L| = 1) where it is smallest in magnitude.
  double phaseMarginDeg = std::numeric_limits<double>::infinity();
  double phaseMarginFrequencyHz = std::numeric_limits<double>::quiet_NaN();  ///< [Hz]
};

/// |z| within this of 1 counts as on the unit circle (undamped modes the vanes cannot drive):
/// such a loop is called stable (marginally), as Re s = 0 in the continuous analysis.
inline constexpr double kUnitCircleTolerance = 1e-9;

/// Results of analyzeDiscreteLoop().
struct DiscreteLoopAnalysis {
  ControllerType controller = ControllerType::Attitude;
  int modes = 0;
  double rateHz = 0;
  Eigen::VectorXcd eigenvalues;  ///< z-plane, of Ad (loop states)
  double maxAbsZ = 0;            ///< largest |z|
  bool stable = false;           ///< maxAbsZ <= 1 + kUnitCircleTolerance
  int marginal = 0;              ///< eigenvalues with ||z| - 1| <= kUnitCircleTolerance
  /// largest |z| of the others: how fast the slowest damped (or fastest growing) mode goes
  double maxAbsZOffCircle = 0;
  std::vector<LoopMargins> margins;  ///< per input channel (with margins only)
  Eigen::VectorXd frequencyHz;       ///< [Hz] ascending, up to the Nyquist frequency
  Eigen::MatrixXcd loopResponse;     ///< (frequencies x 8) L of each broken loop
  double minGainMarginDb = std::numeric_limits<double>::infinity();    ///< over the loops
  double minPhaseMarginDeg = std::numeric_limits<double>::infinity();  ///< over the loops
};

/// z-plane eigenvalues, stability and (if \p withMargins) margins and frequency responses.
DiscreteLoopAnalysis analyzeDiscreteLoop(ControllerType type, const ControlModel& model,
                                         const Gains& gains, const DiscreteLoopOptions& options,
                                         bool withMargins = true);

/// Largest |z| of the sampled loop at \p rateHz (eigenvalues only; the min-rate search).
double calcMaxAbsZ(ControllerType type, const ControlModel& model, const Gains& gains,
                   DiscreteLoopOptions options, double rateHz);

/// Margins from a frequency response \p L sampled at ascending \p frequencyHz (crossings found
/// between samples by linear interpolation).
LoopMargins calcLoopMargins(const Eigen::VectorXd& frequencyHz, const Eigen::VectorXcd& L,
                            int channel = 0);

/// Search of the lowest stable rate.
struct MinRateSearch {
  double highHz = 100.0;  ///< [Hz] the scan starts here (must be stable)
  double lowHz = 1e-3;    ///< [Hz] and ends here
  double ratio = 1.1;     ///< [-] step of the geometric scan downwards
  double relTol = 1e-4;   ///< [-] bisection to this relative width
};

/// Result: the lowest rate above which every scanned rate was stable.
struct MinRateResult {
  double minStableRateHz = std::numeric_limits<double>::quiet_NaN();  ///< NaN: high unstable
  double highestUnstableRateHz = 0;  ///< [Hz] upper end of the first unstable bracket (0: none)
  int evaluations = 0;
  bool stableAtLow = false;  ///< every scanned rate down to lowHz was stable
};

/// Scans from \p s.highHz down by \p s.ratio until \p stableAt is false, then bisects that
/// bracket (in log rate) to relTol. Stability need not be monotone in the rate (aliased modes):
/// the result is the lowest rate above which the scan and the bisection found no instability.
MinRateResult findMinStableRate(const std::function<bool(double)>& stableAt,
                                const MinRateSearch& s = {});

/// Linearised allocation: d f_K / d z (12 x 8, all three components of each vane force per unit
/// commanded lateral force) at demand \p z0 and Sun direction \p s_B, by central differences of
/// Allocator::allocate (step \p h [N]) from the angles allocated for z0; no slew limit or lag.
Eigen::Matrix<double, 12, 8> calcAllocationJacobian(const VaneAllocationOptions& options,
                                                    const Eigen::Vector3d& s_B,
                                                    const Vector8d& z0 = Vector8d::Zero(),
                                                    double h = 1e-7);

/// ((6+N) x 8) generalized forces per unit commanded lateral force: [B_U; B_Theta; B_hat] of
/// \p model (all 12 vane-force columns, first \p numModes modes) times \p J.
Eigen::MatrixXd calcLinearisedForceInput(const ModalModel& model, int numModes,
                                         const Eigen::Matrix<double, 12, 8>& J);

}  // namespace sail
