#include "sail/controllers/closed_loop_analysis.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace sail {

namespace {

Eigen::MatrixXd inputMatrix(const ControlModel& m) {
  const int n = 6 + m.numModes();
  Eigen::MatrixXd B(n, kNumLateral);
  B.topRows<3>() = m.B_U;
  B.middleRows<3>(3) = m.B_Theta;
  B.bottomRows(m.numModes()) = m.B_hat;
  return B;
}

// E of the Theory paragraph: the part of B^T x' each law subtracts from y'.
Eigen::MatrixXd subtractedOutput(ControllerType type, const ControlModel& m) {
  const int N = m.numModes();
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(6 + N, kNumLateral);
  if (type == ControllerType::Attitude) return E;
  E.topRows<3>() = m.B_U;
  if (type == ControllerType::Av1) E.bottomRows(N) = m.S_U.transpose() * m.B_U;  // hub velocity
  return E;
}

Eigen::VectorXd symEigenvalues(const Eigen::MatrixXd& A) {
  if (A.rows() == 0) return Eigen::VectorXd();
  const Eigen::MatrixXd S = 0.5 * (A + A.transpose());
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(S, Eigen::EigenvaluesOnly).eigenvalues();
}

double maxAbs(const Eigen::MatrixXd& A) { return A.size() ? A.cwiseAbs().maxCoeff() : 0.0; }

double maxReal(const Eigen::VectorXcd& v) {
  double r = -HUGE_VAL;
  for (Eigen::Index i = 0; i < v.size(); ++i) r = std::max(r, v[i].real());
  return r;
}

void prepare(const ControlModel& model, const Gains& gains) {
  model.validate();
  gains.validate();
}

}  // namespace

Eigen::MatrixXd calcHubToModalTransform(const ControlModel& model) {
  const int N = model.numModes();
  Eigen::MatrixXd T = Eigen::MatrixXd::Identity(6 + N, 6 + N);
  T.block(0, 6, 3, N) = -model.S_U;
  T.block(3, 6, 3, N) = -model.S_Theta;
  return T;
}

LinearFeedback calcLinearFeedback(ControllerType type, const ControlModel& model,
                                  const Gains& gains) {
  prepare(model, gains);
  const Eigen::MatrixXd B = inputMatrix(model);
  LinearFeedback f;
  f.Kp = model.R.transpose() * gains.k * model.R * B.transpose();
  if (type == ControllerType::Attitude) {
    f.Kd = model.R.transpose() * gains.kPrime * model.R * B.transpose();
  } else {
    f.Kd = gains.effectiveKv(model.boomLength) * (B - subtractedOutput(type, model)).transpose();
  }
  return f;
}

LinearFeedback probeLinearFeedback(ControllerType type, const ControlModel& model,
                                   const Gains& gains, double h) {
  prepare(model, gains);
  const int N = model.numModes(), n = 6 + N;
  auto zeroInput = [&] {
    SensorInput in;
    in.eta = Eigen::VectorXd::Zero(N);
    in.etaDot = Eigen::VectorXd::Zero(N);
    return in;
  };
  auto evalLaw = [&](const SensorInput& in) {
    const Measurements m = calcMeasurements(model, in);
    return calcControlLaw(type, model, gains, m, in.v_IB_B);  // av2: exact U-hat-dot
  };
  LinearFeedback f;
  f.Kp.resize(kNumLateral, n);
  f.Kd.resize(kNumLateral, n);
  for (int j = 0; j < n; ++j) {
    Vector8d zp, zm;
    for (int sgn = -1; sgn <= 1; sgn += 2) {
      SensorInput in = zeroInput();
      if (j >= 3 && j < 6) {
        Eigen::Vector3d theta = Eigen::Vector3d::Zero();
        theta[j - 3] = sgn * h;  // rotation vector -> quaternion
        in.q_IB << std::cos(0.5 * h), std::sin(0.5 * h) * theta / h;
      } else if (j >= 6) {
        in.eta[j - 6] = sgn * h;
      }
      // U-hat does not enter any measurement (R B_U^T = 0 and no position sensor of U).
      (sgn > 0 ? zp : zm) = evalLaw(in);
    }
    f.Kp.col(j) = -(zp - zm) / (2.0 * h);
    SensorInput in = zeroInput();
    if (j < 3)
      in.v_IB_B[j] = 1.0;
    else if (j < 6)
      in.w_IB_B[j - 3] = 1.0;
    else
      in.etaDot[j - 6] = 1.0;
    f.Kd.col(j) = -evalLaw(in);
  }
  return f;
}

SecondOrderSystem assembleClosedLoop(ControllerType type, const ControlModel& model,
                                     const Gains& gains) {
  const int N = model.numModes(), n = 6 + N;
  const LinearFeedback f = calcLinearFeedback(type, model, gains);
  const Eigen::MatrixXd B = inputMatrix(model);
  SecondOrderSystem s;
  s.M = Eigen::MatrixXd::Zero(n, n);
  s.M.topLeftCorner<3, 3>() = model.mass * Eigen::Matrix3d::Identity();
  s.M.block<3, 3>(3, 3) = model.inertia;
  s.M.bottomRightCorner(N, N).setIdentity();
  s.K = B * f.Kp;
  s.D = B * f.Kd;
  for (int i = 0; i < N; ++i) {
    s.K(6 + i, 6 + i) += model.omega[i] * model.omega[i];
    s.D(6 + i, 6 + i) += 2.0 * model.zeta[i] * model.omega[i];
  }
  return s;
}

DampingSplit splitControllerDamping(ControllerType type, const ControlModel& model,
                                    const Gains& gains, bool hubCoordinates) {
  const LinearFeedback f = calcLinearFeedback(type, model, gains);
  Eigen::MatrixXd B = inputMatrix(model);
  Eigen::MatrixXd Dc = B * f.Kd;
  Eigen::MatrixXd E = subtractedOutput(type, model);
  if (hubCoordinates) {
    const Eigen::MatrixXd T = calcHubToModalTransform(model);
    Dc = T.transpose() * Dc * T;
    B = T.transpose() * B;
    E = T.transpose() * E;
  }
  DampingSplit sp;
  if (type == ControllerType::Attitude) {
    sp.P = 0.5 * (Dc + Dc.transpose());
    sp.N = Eigen::MatrixXd::Zero(Dc.rows(), Dc.cols());
    sp.S = 0.5 * (Dc - Dc.transpose());
  } else {
    const double g = gains.effectiveKv(model.boomLength);
    const Eigen::MatrixXd Bh = B - 0.5 * E;
    sp.P = g * Bh * Bh.transpose();
    sp.N = -0.25 * g * E * E.transpose();
    sp.S = 0.5 * g * (E * B.transpose() - B * E.transpose());
    // When E = [B_U; 0; 0] (av1 in hub coordinates, av2 in modal ones) this is the paper's
    // Eq. 28 literally, which drops the B_U B_Theta^T blocks of S because B_U B_Theta^T = 0:
    // drop them too, so that the reassembly check below also checks that identity.
    if (E.bottomRows(E.rows() - 3).cwiseAbs().maxCoeff() == 0.0) {
      sp.S.block<3, 3>(0, 3).setZero();
      sp.S.block<3, 3>(3, 0).setZero();
    }
  }
  const double scale = std::max(maxAbs(Dc), 1e-300);
  sp.reassemblyError = maxAbs(sp.P + sp.N + sp.S - Dc) / scale;
  sp.S_symmetryError = maxAbs(sp.S + sp.S.transpose()) / scale;
  const Eigen::VectorXd eP = symEigenvalues(sp.P), eN = symEigenvalues(sp.N);
  sp.P_minEig = eP.size() ? eP.minCoeff() : 0.0;
  sp.N_maxEig = eN.size() ? eN.maxCoeff() : 0.0;
  return sp;
}

Eigen::VectorXcd calcQuadraticEigenvalues(const Eigen::MatrixXd& M, const Eigen::MatrixXd& D,
                                          const Eigen::MatrixXd& K) {
  const Eigen::Index n = M.rows();
  if (n == 0) return Eigen::VectorXcd();
  const Eigen::LDLT<Eigen::MatrixXd> Ml(M);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  A.topRightCorner(n, n).setIdentity();
  A.bottomLeftCorner(n, n) = -Ml.solve(K);
  A.bottomRightCorner(n, n) = -Ml.solve(D);
  return Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues();
}

ClosedLoopAnalysis analyzeClosedLoop(ControllerType type, const ControlModel& model,
                                     const Gains& gains) {
  prepare(model, gains);
  const int N = model.numModes(), n = 6 + N, nae = 3 + N;
  ClosedLoopAnalysis a;
  a.controller = type;
  a.modes = N;
  a.gains = gains;
  a.kV = gains.effectiveKv(model.boomLength);
  a.modal = assembleClosedLoop(type, model, gains);
  const Eigen::MatrixXd T = calcHubToModalTransform(model);
  a.hub.M = T.transpose() * a.modal.M * T;
  a.hub.D = T.transpose() * a.modal.D * T;
  a.hub.K = T.transpose() * a.modal.K * T;

  const SecondOrderSystem& s = a.modal;
  a.eigenvalues = calcQuadraticEigenvalues(s.M, s.D, s.K);
  a.eigenvaluesAttitudeElastic =
      calcQuadraticEigenvalues(s.M.bottomRightCorner(nae, nae), s.D.bottomRightCorner(nae, nae),
                               s.K.bottomRightCorner(nae, nae));
  a.eigenvaluesTrajectory = calcQuadraticEigenvalues(
      s.M.topLeftCorner(3, 3), s.D.topLeftCorner(3, 3), s.K.topLeftCorner(3, 3));
  a.maxRealAll = maxReal(a.eigenvalues);
  a.maxRealAttitudeElastic = maxReal(a.eigenvaluesAttitudeElastic);
  a.maxRealTrajectory = maxReal(a.eigenvaluesTrajectory);
  a.trajectoryFeedbackNorm =
      std::max({maxAbs(s.D.bottomLeftCorner(nae, 3)), maxAbs(s.K.bottomLeftCorner(nae, 3)),
                maxAbs(s.M.bottomLeftCorner(nae, 3))});

  const Eigen::MatrixXd Dae = s.D.bottomRightCorner(nae, nae);
  const Eigen::VectorXd eD = symEigenvalues(Dae),
                        eK = symEigenvalues(s.K.bottomRightCorner(nae, nae));
  const Eigen::VectorXd eDall = symEigenvalues(s.D);
  a.dampingSymMinEig = eD.minCoeff();
  a.dampingSymMaxEig = eD.maxCoeff();
  a.stiffnessSymMinEig = eK.minCoeff();
  a.stiffnessSymMaxEig = eK.maxCoeff();
  a.dampingSymMinEigAll = eDall.minCoeff();
  a.dampingSkewNorm = 0.5 * maxAbs(Dae - Dae.transpose());

  const Eigen::VectorXd hD = symEigenvalues(a.hub.D.bottomRightCorner(nae, nae));
  const Eigen::VectorXd hDall = symEigenvalues(a.hub.D);
  a.hubDampingSymMinEig = hD.minCoeff();
  a.hubDampingSymMaxEig = hD.maxCoeff();
  a.hubDampingSymMinEigAll = hDall.minCoeff();

  a.splitModal = splitControllerDamping(type, model, gains, false);
  a.splitHub = splitControllerDamping(type, model, gains, true);
  (void)n;
  return a;
}

std::vector<std::complex<double>> sortedByRealPart(const Eigen::VectorXcd& v) {
  std::vector<std::complex<double>> s(v.data(), v.data() + v.size());
  std::sort(s.begin(), s.end(), [](auto a, auto b) {
    return a.real() != b.real() ? a.real() > b.real() : a.imag() > b.imag();
  });
  return s;
}

namespace {
nlohmann::json splitJson(const DampingSplit& s) {
  return {{"reassembly_error", s.reassemblyError},
          {"positive_part_min_eig", s.P_minEig},
          {"trajectory_term_max_eig", s.N_maxEig},
          {"skew_part_symmetry_error", s.S_symmetryError}};
}
}  // namespace

std::string closedLoopReportJson(ControllerType type, const Gains& gains,
                                 const ClosedLoopAnalysis& r, const std::string& modelName,
                                 bool withEigenvalues) {
  nlohmann::json j;
  j["controller"] = toString(type);
  j["modes"] = r.modes;
  j["model"] = modelName;
  j["k"] = gains.k;
  j["k_prime"] = gains.kPrime;
  j["k_v"] = r.kV;
  j["max_real_attitude_elastic"] = r.maxRealAttitudeElastic;
  j["max_real_trajectory"] = r.maxRealTrajectory;
  j["max_real_all"] = r.maxRealAll;
  j["trajectory_feedback_norm"] = r.trajectoryFeedbackNorm;
  j["damping_sym_min_eig"] = r.dampingSymMinEig;
  j["damping_sym_max_eig"] = r.dampingSymMaxEig;
  j["damping_skew_norm"] = r.dampingSkewNorm;
  j["stiffness_sym_min_eig"] = r.stiffnessSymMinEig;
  j["stiffness_sym_max_eig"] = r.stiffnessSymMaxEig;
  j["damping_sym_min_eig_all"] = r.dampingSymMinEigAll;
  j["hub_coordinates"] = {{"damping_sym_min_eig", r.hubDampingSymMinEig},
                          {"damping_sym_max_eig", r.hubDampingSymMaxEig},
                          {"damping_sym_min_eig_all", r.hubDampingSymMinEigAll},
                          {"eq28_split", splitJson(r.splitHub)}};
  j["eq28_split_modal"] = splitJson(r.splitModal);
  if (withEigenvalues) {
    nlohmann::json e = nlohmann::json::array();
    for (const auto& z : sortedByRealPart(r.eigenvalues)) e.push_back({z.real(), z.imag()});
    j["eigenvalues"] = e;
  }
  return j.dump(2);
}

}  // namespace sail
