#pragma once
/// \file control.h
/// The paper's collocated sensors and control laws as pure functions (no Simbody): attitude
/// error quaternion (Eq. 23), Euler angles, the collocated measurements (Eq. 7-10, 17 with the
/// large-rotation replacement of docs/theory.md section 7), the three laws `attitude` (Eq. 18-21),
/// `av1` (Eq. 24-25) and `av2` (Eq. 29-31) and the trajectory-velocity estimator of av2
/// (Eq. 36-38). See docs/controllers.md.
///
/// Conventions (docs/theory.md section 3): quaternions are (w, x, y, z), Hamilton product, q maps
/// B components to I; z = [f2_v1 f3_v1 ... f2_v4 f3_v4] in boom-tip frame K_i components.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "sail/geometry/constants.h"
#include "sail/geometry/frames.h"
#include "sail/geometry/lateral.h"
#include "sail/modal_model/modal_model.h"

namespace sail {

/// 8-vectors of the collocated measurements and lateral forces.
using Vector8d = Eigen::Matrix<double, kNumLateral, 1>;

// --- quaternions and Euler angles ------------------------------------------------------

/// Hamilton product a (x) b of quaternions (w, x, y, z).
Eigen::Vector4d multiplyQuaternions(const Eigen::Vector4d& a, const Eigen::Vector4d& b);

/// Attitude error quaternion q_e = q_d^-1 (x) q (paper Eq. 23) of the unit quaternions
/// \p q_d (desired) and \p q (current), both mapping B to I. Returned normalised and the
/// short way round: the sign is flipped when the scalar part is negative, so that the
/// rotation angle of q_e is at most pi and 2 eps_e points the short way.
Eigen::Vector4d calcErrorQuaternion(const Eigen::Vector4d& q_d, const Eigen::Vector4d& q);

/// Quaternion (w, x, y, z) of the body-fixed x1-x2-x3 Euler angles \p theta [rad]:
/// R_IB = R1(theta1) R2(theta2) R3(theta3) (Simbody's BodyRotationSequence XYZ).
Eigen::Vector4d calcQuaternionFromEuler123(const Eigen::Vector3d& theta);

/// Body-fixed x1-x2-x3 Euler angles [rad] of the unit quaternion \p q, theta2 in
/// [-pi/2, pi/2], theta1 and theta3 in (-pi, pi].
Eigen::Vector3d calcEuler123FromQuaternion(const Eigen::Vector4d& q);

/// Rotation matrix R_IB of the unit quaternion \p q (w, x, y, z).
Eigen::Matrix3d calcRotationFromQuaternion(const Eigen::Vector4d& q);

// --- the model seen by the controller --------------------------------------------------

/// The collocated input/output matrices a controller needs, 8 lateral columns only
/// (paper Eq. 9, 14-17; docs/theory.md section 7), with N elastic modes.
struct ControlModel {
  double mass = 0;                                    ///< [kg] total mass m
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  ///< [kg m^2] J about the CM in B
  Eigen::VectorXd omega;                              ///< [rad/s] (N) natural frequencies
  Eigen::VectorXd zeta;                               ///< [-] (N) modal damping ratios
  Matrix3x8 B_U = Matrix3x8::Zero();                  ///< [-] lateral B_U (net force per unit z)
  Matrix3x8 B_Theta = Matrix3x8::Zero();              ///< [m] lateral B_Theta (torque per unit z)
  Eigen::MatrixXd B_hat;                              ///< [kg^-1/2] (N x 8) lateral B_u-hat
  Eigen::MatrixXd S_U;                                ///< [m kg^-1/2] (3 x N) hub translation rows
  Eigen::MatrixXd S_Theta;                            ///< [rad kg^-1/2] (3 x N) hub rotation rows
  Matrix3x8 R = Matrix3x8::Zero();                    ///< [1/m] Eq. 19, calcR(B_Theta)
  double boomLength = 0;                              ///< [m] L_b
  double vaneArea = 0;                                ///< [m^2] A_v of one vane

  int numModes() const { return static_cast<int>(omega.size()); }

  /// The lateral matrices of \p model with its first \p numModes modes (-1: all). Throws
  /// sail::InputError if numModes is outside [0, model.numModes()] (or -1).
  static ControlModel fromModalModel(const ModalModel& model, int numModes = -1);

  /// The rigid part built from the K-frame conventions of docs/theory.md section 3 alone (point
  /// vanes at L_b d_i, mass \p mass, inertia \p inertia), with no elastic modes. Tests use it
  /// to check R, F = R^T, R B_U^T = 0 and B_U B_Theta^T = 0 independently of fem_export.
  static ControlModel fromConventions(double boomLength, double mass,
                                      const Eigen::Matrix3d& inertia,
                                      double vaneArea = kPaperVaneArea);

  /// Checks shapes and finiteness; throws sail::InputError naming the member.
  void validate() const;
};

// --- sensors ---------------------------------------------------------------------------

/// The rigid and elastic state a controller samples (docs/theory.md section 7).
struct SensorInput {
  Eigen::Vector4d q_IB = Eigen::Vector4d(1, 0, 0, 0);          ///< current attitude (w, x, y, z)
  Eigen::Vector4d q_IB_desired = Eigen::Vector4d(1, 0, 0, 0);  ///< target attitude q_d
  Eigen::Vector3d w_IB_B = Eigen::Vector3d::Zero();            ///< [rad/s] angular velocity Omega_B
  Eigen::Vector3d v_IB_B = Eigen::Vector3d::Zero();  ///< [m/s] CM velocity U-hat-dot, in B
  Eigen::VectorXd eta;                               ///< (N) modal coordinates
  Eigen::VectorXd etaDot;                            ///< (N) modal rates
};

/// The collocated measurements (Eq. 7-10, 17, 23; docs/theory.md section 7).
struct Measurements {
  Eigen::Vector3d Ry = Eigen::Vector3d::Zero();      ///< [rad] R y = 2 eps_e + R B_hat^T eta
  Eigen::Vector3d Ry_dot = Eigen::Vector3d::Zero();  ///< [rad/s] R y' = Omega_B + R B_hat^T eta'
  Vector8d y_dot = Vector8d::Zero();  ///< [m/s] y' = B_U^T v + B_Th^T Omega + B_hat^T eta'
  Eigen::Vector3d v_hub_B = Eigen::Vector3d::Zero();  ///< [m/s] hub velocity U-dot = v + S_U eta'
};

/// Gaussian noise and constant bias of each sensor group (all off by default).
struct SensorNoiseOptions {
  double attitudeSigma = 0;     ///< [rad] on each component of R y
  double attitudeBias = 0;      ///< [rad] added to each component of R y
  double rateSigma = 0;         ///< [rad/s] on each component of R y'
  double rateBias = 0;          ///< [rad/s]
  double tipVelocitySigma = 0;  ///< [m/s] on each component of y'
  double tipVelocityBias = 0;   ///< [m/s]
  double hubVelocitySigma = 0;  ///< [m/s] on each component of the hub velocity
  double hubVelocityBias = 0;   ///< [m/s]
  std::uint64_t seed = 1;       ///< random seed (runs are reproducible)
  bool enabled() const;
};

/// Noise-free measurements of \p in for \p model (large-rotation form, docs/theory.md section 7).
/// Throws sail::InputError if eta or etaDot does not have N entries.
Measurements calcMeasurements(const ControlModel& model, const SensorInput& in);

/// Generator state of SensorNoise: xoshiro256** (Blackman & Vigna), four 64-bit words, so that
/// a controller can keep it in a Simbody discrete variable (controllers.h) and a checkpoint can
/// store it exactly.
using NoiseGeneratorState = std::array<std::uint64_t, 4>;

/// Adds noise and bias to measurements; owns the random generator (xoshiro256**, seeded with
/// splitmix64 from the seed; normals by Box-Muller, one per pair of uniforms, no cached spare,
/// so the four words are the whole generator state).
class SensorNoise {
 public:
  /// Throws sail::InputError for a negative sigma.
  explicit SensorNoise(const SensorNoiseOptions& options = {});
  void apply(Measurements& m);
  const SensorNoiseOptions& getOptions() const { return options_; }
  /// The generator state (changes with every draw).
  const NoiseGeneratorState& getGeneratorState() const { return rng_; }
  void setGeneratorState(const NoiseGeneratorState& state) { rng_ = state; }
  /// The state a generator seeded with \p seed starts from.
  static NoiseGeneratorState seededState(std::uint64_t seed);
  /// One standard normal draw.
  double drawNormal();

 private:
  std::uint64_t next();
  SensorNoiseOptions options_;
  NoiseGeneratorState rng_{};
};

// --- control laws ----------------------------------------------------------------------

/// The three controllers, named `attitude`, `av1`, `av2` throughout the project.
enum class ControllerType { Attitude, Av1, Av2 };

/// The one table of the controllers' names, in the order attitude, av1, av2. Every parser and
/// printer of a controller name (scenario files, CLIs, Python, output folders) uses it.
const std::vector<std::pair<ControllerType, std::string>>& controllerTypeNames();
/// "attitude", "av1", "av2".
std::string toString(ControllerType type);
/// Inverse of toString; throws sail::InputError listing the valid names.
ControllerType parseControllerType(const std::string& name);

/// Controller gains (docs/theory.md section 4 and 7, "Gains").
struct Gains {
  double k = 5.0;          ///< [N m] proportional attitude gain (all laws)
  double kPrime = 2500.0;  ///< [N m s/rad] attitude law's derivative gain k' (Eq. 20)
  /// [N s/m] tip-velocity gain of av1/av2 (Eq. 25, 31); <= 0 or NaN selects the default
  /// k'/(2 L_b^2), which gives the same rigid roll and pitch damping as the attitude law.
  double kV = -1.0;

  /// k_v actually used for a boom length \p L_b [m].
  double effectiveKv(double boomLength) const;
  /// Throws sail::InputError unless k > 0 and k' > 0 (finite).
  void validate() const;
};

/// Collocated attitude PD, Eq. 20-21: T_c = -k R y - k' R y', z = R^T T_c [N].
Vector8d calcAttitudeLaw(const ControlModel& model, const Gains& gains, const Measurements& m);

/// First attitude and vibration law, Eq. 24-25: z = -R^T k R y - k_v y~' with
/// y~' = y' - B_U^T U-dot_hub (hub velocity) [N].
Vector8d calcAv1Law(const ControlModel& model, const Gains& gains, const Measurements& m);

/// Second attitude and vibration law, Eq. 30-31 with Eq. 35-36:
/// z = -R^T k R y - k_v (y' - B_U^T U-hat-dot) [N], where \p v_traj_B is the trajectory
/// (CM) velocity U-hat-dot in B [m/s], exact or from TrajectoryVelocityEstimator.
Vector8d calcAv2Law(const ControlModel& model, const Gains& gains, const Measurements& m,
                    const Eigen::Vector3d& v_traj_B);

/// Dispatch on \p type; \p v_traj_B is used by av2 only.
Vector8d calcControlLaw(ControllerType type, const ControlModel& model, const Gains& gains,
                        const Measurements& m, const Eigen::Vector3d& v_traj_B);

// --- trajectory-velocity estimator (Eq. 36-38) ------------------------------------------

/// Options of the av2 trajectory-velocity estimator.
struct EstimatorOptions {
  /// [Hz] first-order low-pass cut-off f_c (> 0). The same default as the scenarios'
  /// `estimator.cutoff_hz` (ScenarioConfig::estimatorCutoffHz; a test keeps them equal).
  double cutoffFrequency = 0.001;
  /// true: U-hat-dot_est = LP(U-dot_hub - U2) + U2 (complementary form: the filter sees the
  /// SRP-driven part U1 only, Eq. 37); false: LP(U-dot_hub) + U2 (the paper's words literally).
  bool complementary = true;
};

/// Estimates the trajectory velocity U-hat-dot (Eq. 36-38): U-hat-dot = U1-dot + U2-dot with
/// m U2-ddot = sum of vane forces (integrated exactly over each hold interval) and U1-dot
/// from a first-order low-pass filter of the hub velocity. Works in I components (so that a
/// rotating B does not make a constant velocity look like a signal) and returns B components.
class TrajectoryVelocityEstimator {
 public:
  /// Throws sail::InputError for mass <= 0 or cut-off <= 0.
  TrajectoryVelocityEstimator(double mass, const EstimatorOptions& options = {});
  /// Sets U1 to \p v_hub_I and U2 to zero.
  void reset(const Eigen::Vector3d& v_hub_I = Eigen::Vector3d::Zero());
  /// One sample at time step \p dt [s] since the previous one: \p F_prev_I is the net vane
  /// force held over that interval [N, in I], \p v_hub_I the measured hub velocity [m/s].
  /// Returns the estimate in I [m/s].
  Eigen::Vector3d update(double dt, const Eigen::Vector3d& F_prev_I,
                         const Eigen::Vector3d& v_hub_I);
  Eigen::Vector3d getEstimate_I() const { return lowPass_I_ + vaneIntegral_I_; }
  /// The estimator's memory: the low-pass output U1 and the vane-force integral U2 [m/s, in I]
  /// (a controller keeps them in the Simbody State, controllers.h).
  const Eigen::Vector3d& getLowPass_I() const { return lowPass_I_; }
  const Eigen::Vector3d& getVaneIntegral_I() const { return vaneIntegral_I_; }
  void setMemory(const Eigen::Vector3d& lowPass_I, const Eigen::Vector3d& vaneIntegral_I) {
    lowPass_I_ = lowPass_I;
    vaneIntegral_I_ = vaneIntegral_I;
  }

 private:
  double mass_;
  EstimatorOptions options_;
  Eigen::Vector3d lowPass_I_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d vaneIntegral_I_ = Eigen::Vector3d::Zero();
};

}  // namespace sail
