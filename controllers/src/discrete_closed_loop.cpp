#include "sail/controllers/discrete_closed_loop.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>

#include "sail/common/errors.h"
#include "sail/modal_model/modal_model.h"

namespace sail {

ZohDiscretization discretizeZoh(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double T) {
  if (!(T > 0) || !std::isfinite(T))
    throw sail::InputError("discretizeZoh: T = " + sail::formatNumber(T) + " s, must be > 0");
  const Eigen::Index n = A.rows(), m = B.cols();
  if (A.cols() != n || B.rows() != n)
    throw sail::InputError("discretizeZoh: A must be square and B have as many rows");
  Eigen::MatrixXd aug = Eigen::MatrixXd::Zero(n + m, n + m);
  aug.topLeftCorner(n, n) = A * T;
  aug.topRightCorner(n, m) = B * T;
  const Eigen::MatrixXd e = aug.exp();
  return {e.topLeftCorner(n, n), e.topRightCorner(n, m)};
}

namespace {

Eigen::MatrixXd lateralInput(const ControlModel& m) {
  Eigen::MatrixXd B(6 + m.numModes(), kNumLateral);
  B.topRows<3>() = m.B_U;
  B.middleRows<3>(3) = m.B_Theta;
  B.bottomRows(m.numModes()) = m.B_hat;
  return B;
}

// The plant over one held sample in the full coordinates [x (n), x' (n)], x = [U, Theta, eta]:
// the rigid body in closed form, each mode from the exponential of its 3 x 3 augmented matrix.
ZohDiscretization plantZoh(const ControlModel& m, const Eigen::MatrixXd& Bin, double T) {
  const int N = m.numModes(), n = 6 + N;
  ZohDiscretization z;
  z.Phi = Eigen::MatrixXd::Identity(2 * n, 2 * n);
  z.Gamma = Eigen::MatrixXd::Zero(2 * n, kNumLateral);
  Eigen::Matrix<double, 6, 6> Minv = Eigen::Matrix<double, 6, 6>::Zero();
  Minv.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() / m.mass;
  Minv.bottomRightCorner<3, 3>() = m.inertia.inverse();
  const Eigen::MatrixXd acc = Minv * Bin.topRows(6);  // rigid accelerations per unit force
  for (int i = 0; i < 6; ++i) z.Phi(i, n + i) = T;
  z.Gamma.topRows(6) = 0.5 * T * T * acc;
  z.Gamma.middleRows(n, 6) = T * acc;
  for (int i = 0; i < N; ++i) {
    Eigen::Matrix3d aug = Eigen::Matrix3d::Zero();
    aug << 0, 1, 0, -m.omega[i] * m.omega[i], -2 * m.zeta[i] * m.omega[i], 1, 0, 0, 0;
    const Eigen::Matrix3d augT = aug * T;
    const Eigen::Matrix3d e = augT.exp();
    const int p = 6 + i, v = n + 6 + i;
    z.Phi(p, p) = e(0, 0);
    z.Phi(p, v) = e(0, 1);
    z.Phi(v, p) = e(1, 0);
    z.Phi(v, v) = e(1, 1);
    z.Gamma.row(p) = e(0, 2) * Bin.row(6 + i);
    z.Gamma.row(v) = e(1, 2) * Bin.row(6 + i);
  }
  return z;
}

// Indices into [x, x'] of the loop states: Theta, eta, Theta', eta' (and U' with the estimator).
std::vector<int> loopIndices(int n, bool withTrajectoryVelocity) {
  std::vector<int> idx;
  for (int i = 3; i < n; ++i) idx.push_back(i);
  for (int i = withTrajectoryVelocity ? n : n + 3; i < 2 * n; ++i) idx.push_back(i);
  return idx;
}

Eigen::MatrixXd selectRows(const Eigen::MatrixXd& A, const std::vector<int>& idx) {
  Eigen::MatrixXd r(static_cast<Eigen::Index>(idx.size()), A.cols());
  for (std::size_t i = 0; i < idx.size(); ++i) r.row(static_cast<Eigen::Index>(i)) = A.row(idx[i]);
  return r;
}

Eigen::MatrixXd selectCols(const Eigen::MatrixXd& A, const std::vector<int>& idx) {
  return selectRows(A.transpose(), idx).transpose();
}

void validateLoopInputs(ControllerType type, const ControlModel& model, const Gains& gains,
                        const DiscreteLoopOptions& o) {
  model.validate();
  gains.validate();
  if (!(o.rateHz > 0) || !std::isfinite(o.rateHz))
    throw sail::InputError("DiscreteLoopOptions: rateHz = " + sail::formatNumber(o.rateHz) +
                           " Hz, must be > 0");
  if (o.estimator && type != ControllerType::Av2)
    throw sail::InputError("DiscreteLoopOptions: the estimator is av2's (controller " +
                           toString(type) + ")");
  if (o.forceInput.size() &&
      (o.forceInput.rows() != 6 + model.numModes() || o.forceInput.cols() != kNumLateral))
    throw sail::InputError("DiscreteLoopOptions: forceInput must be (6 + N) x 8 = " +
                           std::to_string(6 + model.numModes()) + " x 8");
  if (o.estimator) {
    // The estimator's own checks (mass and cut-off), with its error message.
    TrajectoryVelocityEstimator check(model.mass, o.estimatorOptions);
    (void)check;
  }
}

// Appends av2's estimator memory [U1, U2, u_prev] (Eq. 36-38, TrajectoryVelocityEstimator) to
// the loop [F, H, Kz] built over the loop states [Theta, eta, U', Theta', eta'].
void appendEstimator(const ControlModel& m, const Gains& gains, const DiscreteLoopOptions& o,
                     const Eigen::MatrixXd& Bin, double T, DiscreteLoop& L) {
  const int N = m.numModes(), nx = static_cast<int>(L.F.rows()), ns = nx + 14;
  const double a = 1.0 - std::exp(-2.0 * kPi * o.estimatorOptions.cutoffFrequency * T);
  const double c = o.estimatorOptions.complementary ? 1.0 : 0.0;
  const int iU1 = nx, iU2 = nx + 3, iUp = nx + 6;
  // Hub velocity v + S_U eta' over the loop states [Theta, eta, U', Theta', eta']: the
  // velocities start at 3 + N.
  const int vStart = 3 + N;
  Eigen::MatrixXd hub = Eigen::MatrixXd::Zero(3, ns);
  hub.middleCols(vStart, 3).setIdentity();
  hub.middleCols(vStart + 6, N) = m.S_U;
  // U2_k = U2_{k-1} + T/m F_net(u_{k-1}); U1_k = (1-a) U1_{k-1} + a (v_hub - c U2_k).
  Eigen::MatrixXd P2 = Eigen::MatrixXd::Zero(3, ns);
  P2.middleCols(iU2, 3).setIdentity();
  P2.middleCols(iUp, 8) = T / m.mass * Bin.topRows(3);
  Eigen::MatrixXd P1 = Eigen::MatrixXd::Zero(3, ns);
  P1.middleCols(iU1, 3) = (1.0 - a) * Eigen::Matrix3d::Identity();
  P1 += a * (hub - c * P2);
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(ns, ns), H = Eigen::MatrixXd::Zero(ns, 8);
  F.topLeftCorner(nx, nx) = L.F;
  F.middleRows(iU1, 3) = P1;
  F.middleRows(iU2, 3) = P2;
  H.topRows(nx) = L.H;
  H.bottomRows(8).setIdentity();  // u_prev: the force applied over this interval
  Eigen::MatrixXd Kz = Eigen::MatrixXd::Zero(8, ns);
  Kz.leftCols(nx) = L.Kz;
  Kz += gains.effectiveKv(m.boomLength) * m.B_U.transpose() * (P1 + P2);  // + k_v B_U^T est
  L.F = F;
  L.H = H;
  L.Kz = Kz;
}

}  // namespace

DiscreteLoop buildDiscreteLoop(ControllerType type, const ControlModel& model, const Gains& gains,
                               const DiscreteLoopOptions& o) {
  validateLoopInputs(type, model, gains, o);
  const int n = 6 + model.numModes();
  const double T = 1.0 / o.rateHz;
  const Eigen::MatrixXd Bin = o.forceInput.size() ? o.forceInput : lateralInput(model);
  const ZohDiscretization plant = plantZoh(model, Bin, T);
  // The law z = -Kp x - Kd x' (closed_loop_analysis.h); with the estimator av2 subtracts
  // B_U^T of the estimate instead of the exact U-hat' (added in appendEstimator).
  LinearFeedback f = calcLinearFeedback(o.estimator ? ControllerType::Av1 : type, model, gains);
  if (o.estimator) f.Kd = gains.effectiveKv(model.boomLength) * lateralInput(model).transpose();
  Eigen::MatrixXd Kfull(kNumLateral, 2 * n);
  Kfull << -f.Kp, -f.Kd;
  const std::vector<int> idx = loopIndices(n, o.estimator);
  DiscreteLoop L;
  L.period = T;
  L.F = selectCols(selectRows(plant.Phi, idx), idx);
  L.H = selectRows(plant.Gamma, idx);
  L.Kz = selectCols(Kfull, idx);
  if (o.estimator) appendEstimator(model, gains, o, Bin, T, L);
  L.Ad = L.F + L.H * L.Kz;
  return L;
}

double calcMaxAbsZ(ControllerType type, const ControlModel& model, const Gains& gains,
                   DiscreteLoopOptions options, double rateHz) {
  options.rateHz = rateHz;
  const DiscreteLoop L = buildDiscreteLoop(type, model, gains, options);
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(L.Ad, false).eigenvalues();
  return ev.size() ? ev.cwiseAbs().maxCoeff() : 0.0;
}

LoopMargins calcLoopMargins(const Eigen::VectorXd& f, const Eigen::VectorXcd& L, int channel) {
  LoopMargins m;
  m.channel = channel;
  for (Eigen::Index k = 0; k + 1 < f.size(); ++k) {
    const std::complex<double> a = L[k], b = L[k + 1];
    // Gain crossing |L| = 1 (interpolated in log |L|).
    const double la = std::log(std::abs(a)), lb = std::log(std::abs(b));
    if ((la > 0) != (lb > 0) && std::isfinite(la) && std::isfinite(lb)) {
      const double t = la / (la - lb);
      const std::complex<double> c = a + t * (b - a);
      const double pm = std::arg(-c) * 180.0 / kPi;  // 180 + arg L, in (-180, 180]
      if (std::abs(pm) < std::abs(m.phaseMarginDeg)) {
        m.phaseMarginDeg = pm;
        m.phaseMarginFrequencyHz = f[k] + t * (f[k + 1] - f[k]);
      }
    }
    // Phase crossing: L real negative (Im L changes sign with Re L < 0).
    if ((a.imag() > 0) != (b.imag() > 0) && a.imag() != b.imag()) {
      const double t = a.imag() / (a.imag() - b.imag());
      const double re = a.real() + t * (b.real() - a.real());
      if (re >= 0) continue;
      const double gm = -20.0 * std::log10(-re);
      if (gm > 0 && gm < m.gainMarginDb) {
        m.gainMarginDb = gm;
        m.gainMarginFrequencyHz = f[k] + t * (f[k + 1] - f[k]);
      } else if (gm <= 0 && gm > m.lowerGainMarginDb) {
        m.lowerGainMarginDb = gm;
      }
    }
  }
  return m;
}

namespace {

// Frequencies [Hz] up to the Nyquist frequency: a log grid, densified around each closed-loop
// eigenvalue near the unit circle (the lightly damped, possibly aliased, modes).
Eigen::VectorXd frequencyGrid(const Eigen::VectorXcd& ev, double T) {
  const double fNyq = 0.5 / T, fLow = std::min(1e-6, 1e-3 * fNyq);
  std::vector<double> f;
  const int nLog = 400;
  for (int i = 0; i <= nLog; ++i) f.push_back(fLow * std::pow(fNyq / fLow, double(i) / nLog));
  const double offsets[] = {-20,  -10, -5, -3,  -2, -1.5, -1, -0.5, -0.25, 0,
                            0.25, 0.5, 1,  1.5, 2,  3,    5,  10,   20};
  for (Eigen::Index k = 0; k < ev.size(); ++k) {
    const double r = std::abs(ev[k]), th = std::abs(std::arg(ev[k]));
    // On the unit circle: undamped modes no input drives, absent from every loop response.
    if (r < 0.5 || th < 1e-12 || std::abs(r - 1.0) <= kUnitCircleTolerance) continue;
    const double fk = th / (2 * kPi * T), zeta = std::max(std::abs(std::log(r)) / th, 1e-7);
    for (double o : offsets) {
      const double fi = fk * (1.0 + o * zeta);
      if (fi > fLow && fi < fNyq) f.push_back(fi);
    }
  }
  f.push_back(fNyq * (1.0 - 1e-9));
  std::sort(f.begin(), f.end());
  f.erase(std::unique(f.begin(), f.end()), f.end());
  return Eigen::Map<Eigen::VectorXd>(f.data(), static_cast<Eigen::Index>(f.size()));
}

// L_i(e^{j w T}) of the 8 loops from the eigen-decomposition Ad = V diag(lambda) V^-1: with the
// closed-loop transfer g_i = Kz_i (zI - Ad)^-1 H_i, breaking loop i gives L_i = -g_i / (1 + g_i)
// (Sherman-Morrison: the other loops stay closed).
void loopResponses(const DiscreteLoop& L, const Eigen::EigenSolver<Eigen::MatrixXd>& es,
                   DiscreteLoopAnalysis& a) {
  const Eigen::MatrixXcd V = es.eigenvectors();
  const Eigen::VectorXcd lam = es.eigenvalues();
  const Eigen::MatrixXcd C = L.Kz.cast<std::complex<double>>() * V;
  const Eigen::MatrixXcd Bm = V.partialPivLu().solve(L.H.cast<std::complex<double>>());
  // Residues of g_i at each eigenvalue; those at round-off level (modes channel i neither
  // drives nor sees) are dropped, so that no 0/0 appears next to an undamped mode.
  Eigen::MatrixXcd res(lam.size(), kNumLateral);
  for (int i = 0; i < kNumLateral; ++i) {
    res.col(i) = (C.row(i).transpose().array() * Bm.col(i).array()).matrix();
    const double cut =
        1e-13 * (C.row(i).cwiseAbs().transpose().array() * Bm.col(i).cwiseAbs().array()).maxCoeff();
    for (Eigen::Index k = 0; k < lam.size(); ++k)
      if (std::abs(res(k, i)) <= cut) res(k, i) = 0.0;
  }
  a.frequencyHz = frequencyGrid(lam, L.period);
  a.loopResponse.resize(a.frequencyHz.size(), kNumLateral);
  for (Eigen::Index k = 0; k < a.frequencyHz.size(); ++k) {
    const std::complex<double> z = std::polar(1.0, 2 * kPi * a.frequencyHz[k] * L.period);
    const Eigen::VectorXcd w = (z - lam.array()).inverse().matrix();
    for (int i = 0; i < kNumLateral; ++i) {
      const std::complex<double> g = (res.col(i).array() * w.array()).sum();
      a.loopResponse(k, i) = -g / (1.0 + g);
    }
  }
}

}  // namespace

DiscreteLoopAnalysis analyzeDiscreteLoop(ControllerType type, const ControlModel& model,
                                         const Gains& gains, const DiscreteLoopOptions& options,
                                         bool withMargins) {
  const DiscreteLoop L = buildDiscreteLoop(type, model, gains, options);
  DiscreteLoopAnalysis a;
  a.controller = type;
  a.modes = model.numModes();
  a.rateHz = options.rateHz;
  if (withMargins) {
    const Eigen::EigenSolver<Eigen::MatrixXd> es(L.Ad, true);
    a.eigenvalues = es.eigenvalues();
    loopResponses(L, es, a);
    for (int i = 0; i < kNumLateral; ++i) {
      a.margins.push_back(calcLoopMargins(a.frequencyHz, a.loopResponse.col(i), i));
      a.minGainMarginDb = std::min(a.minGainMarginDb, a.margins.back().gainMarginDb);
      const double pm = a.margins.back().phaseMarginDeg;
      if (std::abs(pm) < std::abs(a.minPhaseMarginDeg)) a.minPhaseMarginDeg = pm;
    }
  } else {
    a.eigenvalues = Eigen::EigenSolver<Eigen::MatrixXd>(L.Ad, false).eigenvalues();
  }
  a.maxAbsZ = a.eigenvalues.size() ? a.eigenvalues.cwiseAbs().maxCoeff() : 0.0;
  a.stable = a.maxAbsZ <= 1.0 + kUnitCircleTolerance;
  for (Eigen::Index k = 0; k < a.eigenvalues.size(); ++k) {
    const double r = std::abs(a.eigenvalues[k]);
    if (std::abs(r - 1.0) <= kUnitCircleTolerance)
      ++a.marginal;
    else
      a.maxAbsZOffCircle = std::max(a.maxAbsZOffCircle, r);
  }
  return a;
}

MinRateResult findMinStableRate(const std::function<bool(double)>& stableAt,
                                const MinRateSearch& s) {
  if (!(s.highHz > s.lowHz) || !(s.lowHz > 0) || !(s.ratio > 1) || !(s.relTol > 0))
    throw sail::InputError("findMinStableRate: need highHz > lowHz > 0, ratio > 1, relTol > 0");
  MinRateResult r;
  ++r.evaluations;
  if (!stableAt(s.highHz)) {
    r.highestUnstableRateHz = s.highHz;
    return r;
  }
  double stable = s.highHz, unstable = 0;
  while (stable > s.lowHz) {
    const double next = std::max(stable / s.ratio, s.lowHz);
    ++r.evaluations;
    if (!stableAt(next)) {
      unstable = next;
      break;
    }
    stable = next;
  }
  if (unstable == 0) {
    r.minStableRateHz = stable;
    r.stableAtLow = true;
    return r;
  }
  while (stable / unstable > 1.0 + s.relTol) {
    const double mid = std::sqrt(stable * unstable);
    ++r.evaluations;
    (stableAt(mid) ? stable : unstable) = mid;
  }
  r.minStableRateHz = stable;
  r.highestUnstableRateHz = unstable;
  return r;
}

Eigen::Matrix<double, 12, 8> calcAllocationJacobian(const VaneAllocationOptions& options,
                                                    const Eigen::Vector3d& s_B, const Vector8d& z0,
                                                    double h) {
  if (!(h > 0) || !std::isfinite(h))
    throw sail::InputError("calcAllocationJacobian: h = " + sail::formatNumber(h) +
                           " N, must be > 0");
  VaneAllocationOptions o = options;
  o.slewRateLimit = 0;
  o.lagTimeConstant = 0;
  Allocator alloc(o);
  const AllocationResult base = alloc.allocate(s_B, z0, Vector8d::Zero());
  Eigen::Matrix<double, 12, 8> J;
  for (int j = 0; j < kNumLateral; ++j) {
    Vector8d dz = Vector8d::Zero();
    dz[j] = h;
    const AllocationResult p = alloc.allocate(s_B, z0 + dz, base.alpha);
    const AllocationResult m = alloc.allocate(s_B, z0 - dz, base.alpha);
    J.col(j) = (p.f_K - m.f_K) / (2.0 * h);
  }
  return J;
}

Eigen::MatrixXd calcLinearisedForceInput(const ModalModel& model, int numModes,
                                         const Eigen::Matrix<double, 12, 8>& J) {
  const ModalModelData& d = model.data();
  if (numModes < 0 || numModes > d.omega.size())
    throw sail::InputError("calcLinearisedForceInput: numModes = " + std::to_string(numModes) +
                           " is outside [0, " + std::to_string(d.omega.size()) + "]");
  Eigen::MatrixXd B(6 + numModes, 12);
  B.topRows<3>() = d.B_U;
  B.middleRows<3>(3) = d.B_Theta;
  B.bottomRows(numModes) = d.B_hat.topRows(numModes);
  return B * J;
}

}  // namespace sail
