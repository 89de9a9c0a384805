#include "sail/controllers/control.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "sail/common/choices.h"
#include "sail/common/errors.h"

namespace sail {

namespace {

std::string describeSize(Eigen::Index rows, Eigen::Index cols) {
  std::ostringstream os;
  os << rows << " x " << cols;
  return os.str();
}

void requireSize(const char* what, const Eigen::MatrixXd& m, Eigen::Index rows, Eigen::Index cols) {
  if (m.rows() != rows || m.cols() != cols) {
    throw sail::InputError(std::string("ControlModel: ") + what + " is " +
                           describeSize(m.rows(), m.cols()) + ", expected " +
                           describeSize(rows, cols));
  }
  if (!m.allFinite())
    throw sail::InputError(std::string("ControlModel: ") + what + " has non-finite entries");
}

}  // namespace

// --- quaternions -------------------------------------------------------------------------

Eigen::Vector4d multiplyQuaternions(const Eigen::Vector4d& a, const Eigen::Vector4d& b) {
  const double a0 = a[0], b0 = b[0];
  const Eigen::Vector3d av = a.tail<3>(), bv = b.tail<3>();
  Eigen::Vector4d r;
  r[0] = a0 * b0 - av.dot(bv);
  r.tail<3>() = a0 * bv + b0 * av + av.cross(bv);
  return r;
}

Eigen::Vector4d calcErrorQuaternion(const Eigen::Vector4d& q_d, const Eigen::Vector4d& q) {
  const double nd = q_d.norm(), nq = q.norm();
  if (!(nd > 0) || !(nq > 0) || !std::isfinite(nd) || !std::isfinite(nq))
    throw sail::InputError("calcErrorQuaternion: quaternion of zero or non-finite norm");
  Eigen::Vector4d qdInv(q_d[0], -q_d[1], -q_d[2], -q_d[3]);
  Eigen::Vector4d qe = multiplyQuaternions(qdInv / nd, q / nq);
  if (qe[0] < 0) qe = -qe;  // short way round (docs/theory.md section 3)
  return qe / qe.norm();
}

Eigen::Vector4d calcQuaternionFromEuler123(const Eigen::Vector3d& theta) {
  auto axisQuat = [](int axis, double angle) {
    Eigen::Vector4d q = Eigen::Vector4d::Zero();
    q[0] = std::cos(0.5 * angle);
    q[1 + axis] = std::sin(0.5 * angle);
    return q;
  };
  return multiplyQuaternions(multiplyQuaternions(axisQuat(0, theta[0]), axisQuat(1, theta[1])),
                             axisQuat(2, theta[2]));
}

Eigen::Matrix3d calcRotationFromQuaternion(const Eigen::Vector4d& qIn) {
  const Eigen::Vector4d q = qIn / qIn.norm();
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  Eigen::Matrix3d R;
  R << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y), 2 * (x * y + w * z),
      1 - 2 * (x * x + z * z), 2 * (y * z - w * x), 2 * (x * z - w * y), 2 * (y * z + w * x),
      1 - 2 * (x * x + y * y);
  return R;
}

Eigen::Vector3d calcEuler123FromQuaternion(const Eigen::Vector4d& q) {
  // R = R1(t1) R2(t2) R3(t3): R(0,2) = sin t2, R(1,2) = -sin t1 cos t2, R(2,2) = cos t1 cos t2,
  // R(0,1) = -cos t2 sin t3, R(0,0) = cos t2 cos t3.
  const Eigen::Matrix3d R = calcRotationFromQuaternion(q);
  const double s2 = std::max(-1.0, std::min(1.0, R(0, 2)));
  return {std::atan2(-R(1, 2), R(2, 2)), std::asin(s2), std::atan2(-R(0, 1), R(0, 0))};
}

// --- ControlModel ------------------------------------------------------------------------

ControlModel ControlModel::fromModalModel(const ModalModel& model, int numModes) {
  const ModalModelData& d = model.data();
  const int nAll = static_cast<int>(d.omega.size());
  if (numModes == -1) numModes = nAll;
  if (numModes < 0 || numModes > nAll) {
    throw sail::InputError("ControlModel::fromModalModel(" + model.source() + "): numModes = " +
                           std::to_string(numModes) + " is outside the valid range [0, " +
                           std::to_string(nAll) + "] (or -1 for all)");
  }
  ControlModel c;
  c.mass = d.mass;
  c.inertia = d.inertia;
  c.omega = d.omega.head(numModes);
  c.zeta = d.zeta.size() == nAll ? Eigen::VectorXd(d.zeta.head(numModes))
                                 : Eigen::VectorXd::Zero(numModes);
  c.B_U = selectLateralColumns(d.B_U, d.lateral_columns);
  c.B_Theta = selectLateralColumns(d.B_Theta, d.lateral_columns);
  c.B_hat.resize(numModes, kNumLateral);
  for (int j = 0; j < kNumLateral; ++j) {
    const int col = d.lateral_columns[static_cast<std::size_t>(j)];
    c.B_hat.col(j) = d.B_hat.block(0, col, numModes, 1);
  }
  c.S_U = d.S_U.leftCols(numModes);
  c.S_Theta = d.S_Theta.leftCols(numModes);
  c.R = calcR(c.B_Theta);
  c.boomLength = d.boom_length;
  c.vaneArea = d.vane_area;
  c.validate();
  return c;
}

ControlModel ControlModel::fromConventions(double boomLength, double mass,
                                           const Eigen::Matrix3d& inertia, double vaneArea) {
  ControlModel c;
  c.mass = mass;
  c.inertia = inertia;
  c.boomLength = boomLength;
  c.vaneArea = vaneArea;
  c.omega.resize(0);
  c.zeta.resize(0);
  c.B_hat.resize(0, kNumLateral);
  c.S_U.resize(3, 0);
  c.S_Theta.resize(3, 0);
  for (int i = 1; i <= kNumVanes; ++i) {
    const Eigen::Matrix3d R_BK = calcR_BK(i);
    const Eigen::Vector3d p_tip_B = boomLength * R_BK.col(0);
    for (int j = 0; j < 2; ++j) {
      const Eigen::Vector3d f_B = R_BK.col(1 + j);
      c.B_U.col(2 * (i - 1) + j) = f_B;
      c.B_Theta.col(2 * (i - 1) + j) = p_tip_B.cross(f_B);
    }
  }
  c.R = calcR(c.B_Theta);
  c.validate();
  return c;
}

void ControlModel::validate() const {
  if (!(mass > 0) || !std::isfinite(mass))
    throw sail::InputError("ControlModel: mass = " + sail::formatNumber(mass) + " kg, must be > 0");
  if (!(boomLength > 0) || !std::isfinite(boomLength)) {
    throw sail::InputError("ControlModel: boomLength = " + sail::formatNumber(boomLength) +
                           " m, must be > 0");
  }
  const Eigen::Index n = omega.size();
  requireSize("inertia", inertia, 3, 3);
  requireSize("omega", omega, n, 1);
  requireSize("zeta", zeta, n, 1);
  requireSize("B_U", B_U, 3, kNumLateral);
  requireSize("B_Theta", B_Theta, 3, kNumLateral);
  requireSize("B_hat", B_hat, n, kNumLateral);
  requireSize("S_U", S_U, 3, n);
  requireSize("S_Theta", S_Theta, 3, n);
  requireSize("R", R, 3, kNumLateral);
}

// --- sensors -----------------------------------------------------------------------------

bool SensorNoiseOptions::enabled() const {
  return attitudeSigma != 0 || attitudeBias != 0 || rateSigma != 0 || rateBias != 0 ||
         tipVelocitySigma != 0 || tipVelocityBias != 0 || hubVelocitySigma != 0 ||
         hubVelocityBias != 0;
}

Measurements calcMeasurements(const ControlModel& model, const SensorInput& in) {
  const Eigen::Index n = model.numModes();
  if (in.eta.size() != n || in.etaDot.size() != n) {
    throw sail::InputError("calcMeasurements: eta has " + std::to_string(in.eta.size()) +
                           " and etaDot " + std::to_string(in.etaDot.size()) +
                           " entries, expected N = " + std::to_string(n));
  }
  const Eigen::Vector4d qe = calcErrorQuaternion(in.q_IB_desired, in.q_IB);
  // The products with the (dynamic-size) modal matrices go straight into fixed-size vectors:
  // no temporaries on the heap (this runs at every controller update).
  Vector8d yElastic, yDotElastic;
  Eigen::Vector3d hubElastic;
  yElastic.noalias() = model.B_hat.transpose() * in.eta;
  yDotElastic.noalias() = model.B_hat.transpose() * in.etaDot;
  hubElastic.noalias() = model.S_U * in.etaDot;
  Measurements m;
  m.Ry = 2.0 * qe.tail<3>() + model.R * yElastic;
  m.Ry_dot = in.w_IB_B + model.R * yDotElastic;
  m.y_dot = model.B_U.transpose() * in.v_IB_B + model.B_Theta.transpose() * in.w_IB_B + yDotElastic;
  m.v_hub_B = in.v_IB_B + hubElastic;
  return m;
}

SensorNoise::SensorNoise(const SensorNoiseOptions& options)
    : options_(options), rng_(seededState(options.seed)) {
  const double sigmas[4] = {options.attitudeSigma, options.rateSigma, options.tipVelocitySigma,
                            options.hubVelocitySigma};
  const char* names[4] = {"attitudeSigma", "rateSigma", "tipVelocitySigma", "hubVelocitySigma"};
  for (int i = 0; i < 4; ++i) {
    if (!(sigmas[i] >= 0) || !std::isfinite(sigmas[i])) {
      throw sail::InputError(std::string("SensorNoiseOptions: ") + names[i] + " = " +
                             sail::formatNumber(sigmas[i]) + ", must be >= 0");
    }
  }
}

NoiseGeneratorState SensorNoise::seededState(std::uint64_t seed) {
  // splitmix64 expands the seed into the four words (never all zero).
  NoiseGeneratorState st{};
  std::uint64_t x = seed;
  for (auto& w : st) {
    std::uint64_t z = (x += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    w = z ^ (z >> 31);
  }
  return st;
}

std::uint64_t SensorNoise::next() {
  auto rotl = [](std::uint64_t v, int k) { return (v << k) | (v >> (64 - k)); };
  const std::uint64_t result = rotl(rng_[1] * 5, 7) * 9;
  const std::uint64_t t = rng_[1] << 17;
  rng_[2] ^= rng_[0];
  rng_[3] ^= rng_[1];
  rng_[1] ^= rng_[2];
  rng_[0] ^= rng_[3];
  rng_[2] ^= t;
  rng_[3] = rotl(rng_[3], 45);
  return result;
}

double SensorNoise::drawNormal() {
  // Two uniforms on (0, 1] and [0, 1) from the top 53 bits; Box-Muller's cosine branch.
  const double u1 = (static_cast<double>(next() >> 11) + 1.0) * 0x1.0p-53;
  const double u2 = static_cast<double>(next() >> 11) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

void SensorNoise::apply(Measurements& m) {
  if (!options_.enabled()) return;
  auto perturb = [this](auto& v, double sigma, double bias) {
    for (Eigen::Index i = 0; i < v.size(); ++i) v[i] += bias + sigma * drawNormal();
  };
  perturb(m.Ry, options_.attitudeSigma, options_.attitudeBias);
  perturb(m.Ry_dot, options_.rateSigma, options_.rateBias);
  perturb(m.y_dot, options_.tipVelocitySigma, options_.tipVelocityBias);
  perturb(m.v_hub_B, options_.hubVelocitySigma, options_.hubVelocityBias);
}

// --- laws --------------------------------------------------------------------------------

const std::vector<std::pair<ControllerType, std::string>>& controllerTypeNames() {
  static const std::vector<std::pair<ControllerType, std::string>> table{
      {ControllerType::Attitude, "attitude"},
      {ControllerType::Av1, "av1"},
      {ControllerType::Av2, "av2"}};
  return table;
}

std::string toString(ControllerType type) {
  for (const auto& [t, name] : controllerTypeNames())
    if (t == type) return name;
  throw std::logic_error("ControllerType without a name");
}

ControllerType parseControllerType(const std::string& name) {
  std::vector<std::string> valid;
  for (const auto& [t, n] : controllerTypeNames()) {
    if (n == name) return t;
    valid.push_back(n);
  }
  throw sail::InputError("controller name " + sail::notOneOf(name, valid));
}

double Gains::effectiveKv(double boomLength) const {
  if (kV > 0 && std::isfinite(kV)) return kV;
  return kPrime / (2.0 * boomLength * boomLength);
}

void Gains::validate() const {
  if (!(k > 0) || !std::isfinite(k))
    throw sail::InputError("Gains: k = " + sail::formatNumber(k) + " N m, must be > 0");
  if (!(kPrime > 0) || !std::isfinite(kPrime))
    throw sail::InputError("Gains: kPrime = " + sail::formatNumber(kPrime) +
                           " N m s/rad, must be > 0");
}

Vector8d calcAttitudeLaw(const ControlModel& model, const Gains& gains, const Measurements& m) {
  const Eigen::Vector3d T_c = -gains.k * m.Ry - gains.kPrime * m.Ry_dot;  // Eq. 20
  return model.R.transpose() * T_c;                                       // Eq. 21, F = R^T
}

Vector8d calcAv1Law(const ControlModel& model, const Gains& gains, const Measurements& m) {
  const Vector8d yTildeDot = m.y_dot - model.B_U.transpose() * m.v_hub_B;  // Eq. 24
  return -gains.k * (model.R.transpose() * m.Ry) -
         gains.effectiveKv(model.boomLength) * yTildeDot;  // Eq. 25
}

Vector8d calcAv2Law(const ControlModel& model, const Gains& gains, const Measurements& m,
                    const Eigen::Vector3d& v_traj_B) {
  const Vector8d yTildeDot = m.y_dot - model.B_U.transpose() * v_traj_B;  // Eq. 36
  return -gains.k * (model.R.transpose() * m.Ry) -
         gains.effectiveKv(model.boomLength) * yTildeDot;  // Eq. 31 with Eq. 35
}

Vector8d calcControlLaw(ControllerType type, const ControlModel& model, const Gains& gains,
                        const Measurements& m, const Eigen::Vector3d& v_traj_B) {
  switch (type) {
    case ControllerType::Attitude:
      return calcAttitudeLaw(model, gains, m);
    case ControllerType::Av1:
      return calcAv1Law(model, gains, m);
    case ControllerType::Av2:
      return calcAv2Law(model, gains, m, v_traj_B);
  }
  throw sail::InputError("calcControlLaw: unknown controller type");
}

// --- estimator ---------------------------------------------------------------------------

TrajectoryVelocityEstimator::TrajectoryVelocityEstimator(double mass,
                                                         const EstimatorOptions& options)
    : mass_(mass), options_(options) {
  if (!(mass > 0) || !std::isfinite(mass)) {
    throw sail::InputError("TrajectoryVelocityEstimator: mass = " + sail::formatNumber(mass) +
                           " kg, must be > 0");
  }
  if (!(options.cutoffFrequency > 0) || !std::isfinite(options.cutoffFrequency)) {
    throw sail::InputError("TrajectoryVelocityEstimator: cutoffFrequency = " +
                           sail::formatNumber(options.cutoffFrequency) + " Hz, must be > 0");
  }
}

void TrajectoryVelocityEstimator::reset(const Eigen::Vector3d& v_hub_I) {
  lowPass_I_ = v_hub_I;
  vaneIntegral_I_.setZero();
}

Eigen::Vector3d TrajectoryVelocityEstimator::update(double dt, const Eigen::Vector3d& F_prev_I,
                                                    const Eigen::Vector3d& v_hub_I) {
  if (!(dt >= 0) || !std::isfinite(dt)) {
    throw sail::InputError("TrajectoryVelocityEstimator::update: dt = " + sail::formatNumber(dt) +
                           " s, must be >= 0");
  }
  // Eq. 38, second line: the held force integrates exactly over the interval.
  vaneIntegral_I_ += dt / mass_ * F_prev_I;
  // Exact discretisation of the first-order low-pass x' = w_c (u - x) for a held input.
  const double a = 1.0 - std::exp(-2.0 * kPi * options_.cutoffFrequency * dt);
  const Eigen::Vector3d u =
      options_.complementary ? Eigen::Vector3d(v_hub_I - vaneIntegral_I_) : v_hub_I;
  lowPass_I_ += a * (u - lowPass_I_);
  return getEstimate_I();
}

}  // namespace sail
