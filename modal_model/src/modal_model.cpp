/// \file modal_model.cpp
/// ModalModel construction, truncation, lateral views, Eq. 19 and the validation rules of
/// docs/modal_model.md.

#include "sail/modal_model/modal_model.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "sail/common/errors.h"

namespace sail {
namespace {

// Relative tolerances of the two consistency checks (inertia symmetry, R against Eq. 19).
// Both quantities are computed in double precision from the same data, so 1e-9 leaves six
// orders of magnitude of headroom over round-off and still catches any real inconsistency.
constexpr double kSymmetryRelTol = 1e-9;
constexpr double kRRelTol = 1e-9;

/// Shortest text that reads back as the same double ("0.1", "1e-09", "nan", "-inf").
std::string fmt(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

std::string shapeStr(Eigen::Index r, Eigen::Index c) {
  std::ostringstream s;
  s << "(" << r << " x " << c << ")";
  return s.str();
}

/// Every rule reports in InputChecker's format:
/// "<source>: dataset '<name>' = <value/shape>: <what>, expected <range/shape>".
class Checker : public InputChecker {
 public:
  explicit Checker(const std::string& source) : InputChecker(source, "dataset") {}

  [[noreturn]] void bad(const std::string& name, const std::string& what, const std::string& got,
                        const std::string& expected) const {
    fail(name, got, "", what + ", expected " + expected);
  }

  template <class M>
  void shape(const std::string& name, const M& m, Eigen::Index rows, Eigen::Index cols) const {
    if (m.rows() != rows || m.cols() != cols)
      bad(name, "wrong shape", shapeStr(m.rows(), m.cols()), shapeStr(rows, cols));
  }

  template <class M>
  void finite(const std::string& name, const M& m) const {
    for (Eigen::Index c = 0; c < m.cols(); ++c)
      for (Eigen::Index r = 0; r < m.rows(); ++r)
        if (!std::isfinite(m(r, c))) {
          std::ostringstream where;
          where << "non-finite value at [" << r << "," << c << "]";
          bad(name, where.str(), fmt(m(r, c)), "a finite number");
        }
  }

  void positive(const std::string& name, double v) const {
    if (!(v > 0)) bad(name, "not positive", fmt(v), "> 0");
  }

  void scalarFinite(const std::string& name, double v) const {
    if (!std::isfinite(v)) bad(name, "non-finite value", fmt(v), "a finite number");
  }

  template <class M>
  void indicesInRange(const std::string& name, const M& m, int lo, int hi_exclusive,
                      const std::string& expected) const {
    for (Eigen::Index r = 0; r < m.rows(); ++r)
      for (Eigen::Index c = 0; c < m.cols(); ++c)
        if (m(r, c) < lo || m(r, c) >= hi_exclusive) {
          std::ostringstream where;
          where << "index out of range at [" << r << "," << c << "]";
          bad(name, where.str(), std::to_string(m(r, c)), expected);
        }
  }
};

template <class M>
double maxAbs(const M& m) {
  return m.size() == 0 ? 0.0 : m.cwiseAbs().maxCoeff();
}

void checkRigidBody(const Checker& ck, const ModalModelData& d) {
  ck.scalarFinite("mass", d.mass);
  ck.positive("mass", d.mass);
  ck.finite("inertia", d.inertia);
  const double asym = maxAbs(d.inertia - d.inertia.transpose());
  const double scale = maxAbs(d.inertia);
  if (asym > kSymmetryRelTol * scale)
    ck.bad("inertia", "not symmetric", "max |J - J^T| = " + fmt(asym),
           "<= " + fmt(kSymmetryRelTol) + " * max |J| = " + fmt(kSymmetryRelTol * scale));
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(d.inertia, Eigen::EigenvaluesOnly);
  const double lmin = es.eigenvalues().minCoeff();
  if (!(lmin > 0))
    ck.bad("inertia", "not positive definite", "smallest eigenvalue " + fmt(lmin) + " kg m^2",
           "> 0");
}

void checkModes(const Checker& ck, const ModalModelData& d) {
  const Eigen::Index N = d.omega.size();
  ck.finite("omega", d.omega);
  for (Eigen::Index k = 0; k < N; ++k) {
    if (!(d.omega[k] > 0))
      ck.bad("omega", "element " + std::to_string(k) + " not positive", fmt(d.omega[k]) + " rad/s",
             "> 0");
    if (k > 0 && d.omega[k] < d.omega[k - 1])
      ck.bad("omega", "not ascending at element " + std::to_string(k),
             fmt(d.omega[k]) + " after " + fmt(d.omega[k - 1]), ">= " + fmt(d.omega[k - 1]));
  }
  if (d.zeta.size() != 0) {
    if (d.zeta.size() != N)
      ck.bad("zeta", "wrong size", "(" + std::to_string(d.zeta.size()) + ")",
             "(" + std::to_string(N) + ") or empty (undamped)");
    ck.finite("zeta", d.zeta);
    for (Eigen::Index k = 0; k < N; ++k)
      if (!(d.zeta[k] >= 0))
        ck.bad("zeta", "element " + std::to_string(k) + " negative", fmt(d.zeta[k]), ">= 0");
  }
  if (!d.mode_character.empty() && static_cast<Eigen::Index>(d.mode_character.size()) != N)
    ck.bad("mode_character", "wrong size", "(" + std::to_string(d.mode_character.size()) + ")",
           "(" + std::to_string(N) + ") or empty");
}

void checkVaneInputs(const Checker& ck, const ModalModelData& d) {
  const Eigen::Index N = d.omega.size();
  ck.finite("B_U", d.B_U);
  ck.finite("B_Theta", d.B_Theta);
  ck.shape("B_hat", d.B_hat, N, kNumVaneForces);
  ck.finite("B_hat", d.B_hat);
  std::array<bool, kNumVaneForces> used{};
  for (int j = 0; j < kNumLateral; ++j) {
    const int c = d.lateral_columns[j];
    if (c < 0 || c >= kNumVaneForces)
      ck.bad("lateral_columns", "index out of range at [" + std::to_string(j) + "]",
             std::to_string(c), "0.." + std::to_string(kNumVaneForces - 1));
    if (used[c])
      ck.bad("lateral_columns", "column repeated at [" + std::to_string(j) + "]", std::to_string(c),
             "8 distinct columns");
    used[c] = true;
  }
  ck.finite("R", d.R);
  const Matrix3x8 B_Theta_l = selectLateralColumns(d.B_Theta, d.lateral_columns);
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(B_Theta_l * B_Theta_l.transpose());
  if (lu.rank() < 3)
    ck.bad("B_Theta",
           "lateral columns cannot produce torque about every axis, so R (Eq. 19) "
           "does not exist: B_Theta_l B_Theta_l^T is singular",
           "rank " + std::to_string(lu.rank()), "rank 3");
  const Matrix3x8 R_expected = calcR(B_Theta_l);
  const double err = maxAbs(d.R - R_expected);
  const double scale = maxAbs(R_expected);
  if (err > kRRelTol * scale)
    ck.bad("R", "inconsistent with (B_Theta_l B_Theta_l^T)^-1 B_Theta_l (Eq. 19)",
           "max deviation " + fmt(err) + " 1/m",
           "<= " + fmt(kRRelTol) + " * max |R| = " + fmt(kRRelTol * scale));
}

// SRP, output rows and geometry.
void checkSrpOutputsGeometry(const Checker& ck, const ModalModelData& d) {
  const Eigen::Index N = d.omega.size();
  ck.shape("Q_hat", d.Q_hat, N, 3);
  ck.finite("Q_hat", d.Q_hat);
  ck.scalarFinite("area", d.area);
  ck.positive("area", d.area);
  ck.finite("area_first_moment", d.area_first_moment);

  ck.shape("S_U", d.S_U, 3, N);
  ck.finite("S_U", d.S_U);
  ck.shape("S_Theta", d.S_Theta, 3, N);
  ck.finite("S_Theta", d.S_Theta);
  ck.shape("S_b1_tip", d.S_b1_tip, 3, N);
  ck.finite("S_b1_tip", d.S_b1_tip);
  ck.shape("S_s1", d.S_s1, 3, N);
  ck.finite("S_s1", d.S_s1);

  ck.finite("p_tip_B", d.p_tip_B);
  ck.finite("p_s1_B", d.p_s1_B);
  ck.scalarFinite("boom_length", d.boom_length);
  ck.positive("boom_length", d.boom_length);
  ck.scalarFinite("vane_area", d.vane_area);
  ck.positive("vane_area", d.vane_area);
}

void checkMesh(const Checker& ck, const ModalModelData& d) {
  const Eigen::Index N = d.omega.size();
  const Eigen::Index n_nodes = d.nodes.rows();
  const Eigen::Index T = d.triangles.rows();
  ck.finite("nodes", d.nodes);
  ck.shape("Phi_nodes", d.Phi_nodes, 3 * n_nodes, N);
  ck.finite("Phi_nodes", d.Phi_nodes);
  const std::string node_range =
      "0.." + std::to_string(n_nodes - 1) + " (" + std::to_string(n_nodes) + " nodes)";
  ck.indicesInRange("triangles", d.triangles, 0, static_cast<int>(n_nodes), node_range);
  ck.indicesInRange("boom_segments", d.boom_segments, 0, static_cast<int>(n_nodes), node_range);
  if (d.triangle_quadrant.size() != T)
    ck.bad("triangle_quadrant", "wrong size",
           "(" + std::to_string(d.triangle_quadrant.size()) + ")",
           "(" + std::to_string(T) + "), one per triangle");
  ck.indicesInRange("triangle_quadrant", d.triangle_quadrant, 1, 5, "1..4");
}

// NaN is allowed ("not measurable"); anything else must be finite and inside [lo, hi].
void checkOptionalValues(const Checker& ck, const std::string& name, const Eigen::VectorXd& v,
                         double lo, double hi, const std::string& expected) {
  for (Eigen::Index k = 0; k < v.size(); ++k)
    if (!std::isnan(v[k]) && !(v[k] >= lo && v[k] <= hi))
      ck.bad(name, "element " + std::to_string(k) + " out of range", fmt(v[k]), expected);
}

// The optional mesh-convergence verdict (group /convergence): shapes against N and L, flags
// 0/1, a converged mode has measured values.
void checkConvergence(const Checker& ck, const ModalModelData& d) {
  if (!d.convergence) return;
  const ModeConvergence& c = *d.convergence;
  const Eigen::Index N = d.omega.size(), L = c.mesh_parameter.size();
  if (c.family != "straight" && c.family != "scalloped")
    ck.bad("convergence/family", "unknown mesh family", "'" + c.family + "'",
           "'straight' or 'scalloped'");
  if (L < 2 || L > 3)
    ck.bad("convergence/mesh_parameter", "wrong size", "(" + std::to_string(L) + ")",
           "(2) or (3), one per mesh level");
  ck.finite("convergence/mesh_parameter", c.mesh_parameter);
  for (Eigen::Index l = 0; l < L; ++l)
    ck.positive("convergence/mesh_parameter", c.mesh_parameter[l]);
  ck.shape("convergence/converged", c.converged, N, 1);
  ck.indicesInRange("convergence/converged", c.converged, 0, 2, "0 or 1");
  ck.shape("convergence/relative_change", c.relative_change, N, 1);
  ck.shape("convergence/extrapolated_error", c.extrapolated_error, N, 1);
  ck.shape("convergence/observed_order", c.observed_order, N, 1);
  ck.shape("convergence/subspace_mac", c.subspace_mac, N, 1);
  ck.shape("convergence/frequency", c.frequency, N, L);
  const double inf = std::numeric_limits<double>::infinity();
  checkOptionalValues(ck, "convergence/relative_change", c.relative_change, -inf, inf,
                      "a finite number or NaN");
  checkOptionalValues(ck, "convergence/extrapolated_error", c.extrapolated_error, 0, inf,
                      ">= 0 or NaN");
  checkOptionalValues(ck, "convergence/observed_order", c.observed_order, 0, inf, ">= 0 or NaN");
  checkOptionalValues(ck, "convergence/subspace_mac", c.subspace_mac, 0, 1, "in [0, 1] or NaN");
  for (Eigen::Index l = 0; l < c.frequency.cols(); ++l)
    checkOptionalValues(ck, "convergence/frequency", c.frequency.col(l), 0, inf, ">= 0 or NaN");
  for (Eigen::Index k = 0; k < N; ++k)
    if (c.converged[k] == 1 && (std::isnan(c.relative_change[k]) || std::isnan(c.subspace_mac[k])))
      ck.bad("convergence/converged", "element " + std::to_string(k) + " is 1 (converged)",
             "a NaN relative_change or subspace_mac", "measured values for a converged mode");
}

}  // namespace

void validateModalModel(const ModalModelData& d, const std::string& source) {
  const Checker ck(source);
  checkRigidBody(ck, d);
  checkModes(ck, d);
  checkVaneInputs(ck, d);
  checkSrpOutputsGeometry(ck, d);
  checkMesh(ck, d);
  checkConvergence(ck, d);
}

ModalModel ModalModel::fromData(ModalModelData data, const std::string& source) {
  // Normalise the two optional per-mode fields before validation so that every ModalModel
  // has them at full size: empty zeta means undamped, empty mode_character means unknown.
  const Eigen::Index N = data.omega.size();
  if (data.zeta.size() == 0) data.zeta = Eigen::VectorXd::Zero(N);
  if (data.mode_character.empty()) data.mode_character.assign(N, "unknown");
  validateModalModel(data, source);
  return ModalModel(std::make_shared<const ModalModelData>(std::move(data)), source);
}

ModalModel ModalModel::truncated(int n) const {
  if (n < 0 || n > numModes())  // 0: rigid body only (the mesh and rigid data stay)
    throw sail::InputError(source_ + ": truncated(n): mode count out of range, got " +
                           std::to_string(n) + ", expected 0.." + std::to_string(numModes()));
  ModalModelData d = *data_;
  d.omega = d.omega.head(n).eval();
  d.zeta = d.zeta.head(n).eval();
  d.mode_character.resize(n);
  d.B_hat = d.B_hat.topRows(n).eval();
  d.Q_hat = d.Q_hat.topRows(n).eval();
  d.S_U = d.S_U.leftCols(n).eval();
  d.S_Theta = d.S_Theta.leftCols(n).eval();
  d.S_b1_tip = d.S_b1_tip.leftCols(n).eval();
  d.S_s1 = d.S_s1.leftCols(n).eval();
  d.Phi_nodes = d.Phi_nodes.leftCols(n).eval();
  if (d.convergence) d.convergence = d.convergence->truncated(n);
  return fromData(std::move(d), source_);
}

ModeConvergence ModeConvergence::truncated(int n) const {
  ModeConvergence c = *this;
  c.converged = converged.head(n).eval();
  c.relative_change = relative_change.head(n).eval();
  c.extrapolated_error = extrapolated_error.head(n).eval();
  c.observed_order = observed_order.head(n).eval();
  c.subspace_mac = subspace_mac.head(n).eval();
  c.frequency = frequency.topRows(n).eval();
  return c;
}

Eigen::MatrixXd ModalModel::lateralBhat() const {
  Eigen::MatrixXd out(numModes(), kNumLateral);
  for (int j = 0; j < kNumLateral; ++j) out.col(j) = data_->B_hat.col(data_->lateral_columns[j]);
  return out;
}

Matrix3x8 ModalModel::lateralBU() const {
  return selectLateralColumns(data_->B_U, data_->lateral_columns);
}

Matrix3x8 ModalModel::lateralBTheta() const {
  return selectLateralColumns(data_->B_Theta, data_->lateral_columns);
}

}  // namespace sail
