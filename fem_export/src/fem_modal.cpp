#include "sail/fem_export/fem_modal.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <iomanip>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "sail/common/errors.h"
#include "sail/fem_export/fem_eigen.h"
#include "sail/geometry/constants.h"
#include "sail/geometry/frames.h"
#include "utc_time.h"

#ifndef SAIL_VERSION
#define SAIL_VERSION "unknown"
#endif

namespace sail {

namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Sign convention: the largest-magnitude entry of each column is positive (reproducible).
void normaliseSigns(Eigen::MatrixXd& phi) {
  for (int k = 0; k < phi.cols(); ++k) {
    Eigen::Index i = 0;
    phi.col(k).cwiseAbs().maxCoeff(&i);
    if (phi(i, k) < 0) phi.col(k) *= -1.0;
  }
}

/// (n x 12) nodal loads of unit vane forces, column 3 i + c = K_i axis c at tip i.
Eigen::MatrixXd vaneLoads(const SailFem& fem, std::array<Eigen::Matrix3d, 4>& R_BK) {
  const FeStructure& s = fem.structure;
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(s.numDofs(), kNumVaneForces);
  for (int i = 0; i < kNumVanes; ++i) {
    R_BK[i] = calcR_BK_ofBoom(fem.boom_dir[i]);
    for (int c = 0; c < 3; ++c)
      for (int a = 0; a < 3; ++a) F(s.dof(fem.tip_node[i], a), 3 * i + c) = R_BK[i](a, c);
  }
  return F;
}

/// (n x 3) consistent nodal loads of a unit traction [Pa] along each B axis on all membranes.
Eigen::MatrixXd membraneTractionLoads(const SailFem& fem) {
  const FeStructure& s = fem.structure;
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(s.numDofs(), 3);
  for (const MembraneElement& e : s.membranes()) {
    const double A = calcCstGeometry(s.position(e.n[0]).head<2>(), s.position(e.n[1]).head<2>(),
                                     s.position(e.n[2]).head<2>())
                         .area;
    for (int a = 0; a < 3; ++a)
      for (int c = 0; c < 3; ++c) F(s.dof(e.n[a], c), c) += A / 3.0;
  }
  return F;
}

}  // namespace

RigidBodyProperties calcRigidBodyProperties(const FeStructure& s, const SparseMatrixd& M) {
  RigidBodyProperties rb;
  const Eigen::MatrixXd R0 = s.calcRigidModes(Eigen::Vector3d::Zero());
  const Eigen::MatrixXd MR0 = M * R0;
  const Eigen::MatrixXd G0 = R0.transpose() * MR0;
  rb.mass = G0(0, 0);
  if (!(rb.mass > 0)) throw sail::NumericalError("rigid-body properties: non-positive mass");
  // First moment S = integral of rho p: t_i^T M r_k = e_i . (e_k x S).
  const Eigen::Vector3d S(-G0(2, 4), G0(2, 3), G0(0, 4));
  rb.p_cm_B = S / rb.mass;
  // Round-off of a symmetric structure is snapped to zero so that exported positions and
  // B_Theta are exactly symmetric (1e-12 of the structure's size is far below any tolerance).
  double size = 0;
  for (int n = 0; n < s.numNodes(); ++n) size = std::max(size, s.position(n).norm());
  for (int c = 0; c < 3; ++c)
    if (std::abs(rb.p_cm_B[c]) < 1e-12 * size) rb.p_cm_B[c] = 0.0;
  const Eigen::MatrixXd R = s.calcRigidModes(rb.p_cm_B);
  const Eigen::MatrixXd G = R.transpose() * (M * R);
  rb.inertia = G.bottomRightCorner<3, 3>();
  rb.inertia = 0.5 * (rb.inertia + rb.inertia.transpose()).eval();
  // M-orthonormal rigid basis: R L^-T with G = L L^T.
  Eigen::LLT<Eigen::MatrixXd> llt(G);
  if (llt.info() != Eigen::Success)
    throw sail::NumericalError("rigid-body properties: singular rigid mass");
  rb.rigid_modes = llt.matrixL().solve(R.transpose()).transpose();
  return rb;
}

Eigen::MatrixXd rayleighRitz(const SparseMatrixd& K, const SparseMatrixd& M,
                             const Eigen::MatrixXd& basis, Eigen::VectorXd& lambda,
                             double drop_tol) {
  // M-orthonormalise the basis by an eigen-decomposition of its Gram matrix (drops
  // dependent directions), then diagonalise K in that basis.
  // Columns scaled to unit M-norm first, so that only true linear dependence is dropped
  // (static deflections under different loads differ by orders of magnitude).
  Eigen::MatrixXd Bn = basis;
  for (int k = 0; k < Bn.cols(); ++k) {
    const double nrm = std::sqrt(std::max(0.0, Bn.col(k).dot(M * Bn.col(k))));
    if (nrm > 0) Bn.col(k) /= nrm;
  }
  const Eigen::MatrixXd MB = M * Bn;
  Eigen::MatrixXd Gm = Bn.transpose() * MB;
  Gm = 0.5 * (Gm + Gm.transpose()).eval();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> gs(Gm);
  const double gmax = gs.eigenvalues().maxCoeff();
  std::vector<int> keep;
  for (int k = 0; k < gs.eigenvalues().size(); ++k)
    if (gs.eigenvalues()[k] > drop_tol * drop_tol * gmax) keep.push_back(k);
  Eigen::MatrixXd W(basis.cols(), keep.size());
  for (size_t k = 0; k < keep.size(); ++k)
    W.col(k) = gs.eigenvectors().col(keep[k]) / std::sqrt(gs.eigenvalues()[keep[k]]);
  const Eigen::MatrixXd Q = Bn * W;
  Eigen::MatrixXd Kr = Q.transpose() * (K * Q);
  Kr = 0.5 * (Kr + Kr.transpose()).eval();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Kr);
  lambda = es.eigenvalues();
  Eigen::MatrixXd out = Q * es.eigenvectors();
  // One more M-orthonormalisation pass against round-off.
  for (int k = 0; k < out.cols(); ++k) {
    const double nrm = std::sqrt(out.col(k).dot(M * out.col(k)));
    out.col(k) /= nrm;
  }
  return out;
}

FreeFreeModes calcFreeFreeModes(const FeStructure& s, const SparseMatrixd& K,
                                const SparseMatrixd& M, int num_elastic, double shift,
                                bool relaxed_rigid) {
  FreeFreeModes out;
  out.rigid = calcRigidBodyProperties(s, M);
  const int n = s.numDofs();
  if (num_elastic < 1 || num_elastic + 6 >= n)
    throw sail::InputError("free-free modes: number of elastic modes " +
                           std::to_string(num_elastic) + " out of range [1, " +
                           std::to_string(n - 7) + "]");
  if (shift == 0) {
    // Without a scale from the caller: a small fraction of the mean diagonal ratio.
    shift = -1e-9 * (K.diagonal().sum() / M.diagonal().sum());
  }
  out.shift = shift;
  const EigenPairs ep = solveLowestEigenpairs(K, M, num_elastic + 6, shift);
  out.eigen_seconds = ep.seconds;
  const double lmax = ep.lambda.cwiseAbs().maxCoeff();
  double tol = 1e-6 * lmax;
  if (relaxed_rigid && ep.lambda.size() > 6 && std::abs(ep.lambda[5]) < 1e-2 * ep.lambda[6])
    tol = std::abs(ep.lambda[5]);  // six lowest, separated by a factor 10 in frequency
  std::vector<int> zero, elastic;
  for (int k = 0; k < ep.lambda.size(); ++k)
    (std::abs(ep.lambda[k]) <= tol ? zero : elastic).push_back(k);
  if (zero.size() != 6) {
    std::ostringstream os;
    os << "free-free modes: expected exactly 6 near-zero eigenvalues (|lambda| <= " << tol
       << " rad^2/s^2), found " << zero.size() << "; lowest eigenvalues:";
    for (int k = 0; k < std::min<int>(10, ep.lambda.size()); ++k) os << ' ' << ep.lambda[k];
    throw sail::NumericalError(os.str());
  }
  out.near_zero.resize(6);
  for (int k = 0; k < 6; ++k) out.near_zero[k] = ep.lambda[zero[k]];
  // Elastic modes: remove their rigid components exactly (M-projection), then re-diagonalise.
  const Eigen::MatrixXd& Rm = out.rigid.rigid_modes;
  Eigen::MatrixXd E(n, elastic.size());
  for (size_t k = 0; k < elastic.size(); ++k) E.col(k) = ep.vectors.col(elastic[k]);
  E -= Rm * (Rm.transpose() * (M * E));
  out.phi = rayleighRitz(K, M, E, out.lambda);
  if ((out.lambda.array() <= 0).any())
    throw sail::NumericalError(
        "free-free modes: a non-positive elastic eigenvalue (K indefinite?)");
  normaliseSigns(out.phi);
  return out;
}

const std::array<std::string, 5>& modeCharacterNames() {
  static const std::array<std::string, 5> names{"membrane", "boom in-plane", "boom out-of-plane",
                                                "torsion", "boom axial"};
  return names;
}

std::array<double, 5> calcEnergyFractions(const SailFem& fem, const SparseMatrixd& M,
                                          const Eigen::VectorXd& phi) {
  const FeStructure& s = fem.structure;
  const Eigen::VectorXd e = phi.cwiseProduct(M * phi);
  std::array<double, 5> f{};
  for (int node = 0; node < s.numNodes(); ++node) {
    const int b = fem.node_boom[node];
    if (b < 0) {
      for (int c = 0; c < 3; ++c) f[0] += e[s.dof(node, c)];
      continue;
    }
    // Axis of the boom (the hub counts its in-plane translations as "in-plane").
    const Eigen::Vector3d d = b > 0 ? fem.boom_dir[b - 1] : Eigen::Vector3d::Zero();
    for (int c = 0; c < 3; ++c) {
      const double et = e[s.dof(node, c)];
      const double er = e[s.dof(node, 3 + c)];
      if (c == 2) {
        f[2] += et;  // out-of-plane translation
        f[1] += er;  // rotation about x3: in-plane bending
      } else if (b > 0 && std::abs(d[c]) > 0.5) {
        f[4] += et;  // translation along the boom
        f[3] += er;  // rotation about the boom
      } else {
        f[1] += et;  // in-plane lateral translation
        f[2] += er;  // rotation about an in-plane axis: out-of-plane bending
      }
    }
  }
  return f;
}

std::string classifyMode(const std::array<double, 5>& f) {
  // The membranes carry 8 times the mass of booms and vanes together, so nearly every mode
  // has most of its kinetic energy in the membrane; a mode counts as a boom mode when one boom
  // group holds at least kBoomModeFraction of it.
  int best = 1;
  for (int g = 2; g < 5; ++g)
    if (f[g] > f[best]) best = g;
  return f[best] >= kBoomModeFraction ? modeCharacterNames()[best] : modeCharacterNames()[0];
}

std::string toYaml(const SailDescription& s) {
  std::ostringstream os;
  os.precision(12);
  os << "name: " << s.name << "\n"
     << "sail:\n  side: " << s.side << "\n"
     << "boom:\n  elements: " << s.boom.elements << "\n  area: " << s.boom.area
     << "\n  second_moment: " << s.boom.second_moment
     << "\n  torsion_constant: " << s.boom.torsion_constant
     << "\n  youngs_modulus: " << s.boom.youngs_modulus
     << "\n  poisson_ratio: " << s.boom.poisson_ratio << "\n  density: " << s.boom.density << "\n"
     << "membrane:\n"
     << (s.scalloped() ? "  edges: scalloped\n  element_size: " : "  divisions: ");
  if (s.scalloped())
    os << s.membrane.element_size;
  else
    os << s.membrane.divisions;
  os << "\n  thickness: " << s.membrane.thickness
     << "\n  youngs_modulus: " << s.membrane.youngs_modulus
     << "\n  poisson_ratio: " << s.membrane.poisson_ratio << "\n  density: " << s.membrane.density
     << "\n";
  if (s.scalloped())
    os << "scallop:\n  boom_sag_ratio: " << s.scallop.boom_sag_ratio
       << "\n  outer_sag_ratio: " << s.scallop.outer_sag_ratio << "\n  "
       << (s.scallop.cord_tension > 0 ? "cord_tension: " : "stress: ")
       << (s.scallop.cord_tension > 0 ? s.scallop.cord_tension : s.scallop.stress)
       << "\n  cord_area: " << s.scallop.cord_area
       << "\n  cord_youngs_modulus: " << s.scallop.cord_youngs_modulus
       << "\n  cord_density: " << s.scallop.cord_density << "\n";
  else
    os << "pretension:\n  centroid_von_mises: " << s.centroid_von_mises
       << "\n  corner_force_scale: " << s.corner_force_scale
       << "\n  tension_field: " << (s.tension_field ? "true" : "false") << "\n";
  if (s.edge_cord.enabled)
    os << "edge_cord:\n  enabled: true\n  edges: " << cordEdgesNames().name(s.edge_cord.edges)
       << "\n  attachment: " << cordAttachmentNames().name(s.edge_cord.attachment)
       << "\n  tension: " << s.edge_cord.tension << "\n  area: " << s.edge_cord.area
       << "\n  youngs_modulus: " << s.edge_cord.youngs_modulus
       << "\n  density: " << s.edge_cord.density << "\n";
  os << "hub:\n  mass: " << s.hub_mass << "\n  inertia: [" << s.hub_inertia[0] << ", "
     << s.hub_inertia[1] << ", " << s.hub_inertia[2] << "]\n"
     << "vanes:\n  mass: " << s.vane_mass << "\n  inertia: [" << s.vane_inertia[0] << ", "
     << s.vane_inertia[1] << ", " << s.vane_inertia[2] << "]\n  leg: " << s.vane_leg << "\n"
     << "srp:\n  pressure: " << s.srp_pressure << "\n";
  return os.str();
}

namespace {

using Log = std::function<void(const std::string&)>;

void checkExportOptions(const ExportOptions& opt, int n) {
  if (opt.selection != ModeSelection::Fmax && (opt.modes < 1 || opt.modes + 7 > n))
    throw sail::InputError("modes = " + std::to_string(opt.modes) + " out of range [1, " +
                           std::to_string(n - 7) + "]");
  if (opt.selection == ModeSelection::Fmax && !(opt.fmax > 0))
    throw sail::InputError("fmax = " + formatNumber(opt.fmax) + " Hz: must be > 0");
}

/// Automatic shift: a tenth of the squared fundamental of a uniformly tensioned membrane of
/// the quadrant's size, f ~ sqrt(sigma/rho) / (2 L_b) (sets the scale, nothing else).
double exportShift(const SailFem& fem, const ExportOptions& opt) {
  if (opt.shift != 0) return opt.shift;
  const double stress =
      fem.sail.scalloped() ? fem.prestress.centroid_von_mises : fem.sail.centroid_von_mises;
  const double f_char = std::sqrt(stress / fem.sail.membrane.density) / (2 * fem.boom_length);
  return -0.1 * std::pow(2 * kPi * f_char, 2);
}

/// Candidate modes: the pool for the selection (repeated with twice as many modes until fmax
/// is passed).
FreeFreeModes solveCandidateModes(const SailFem& fem, const SparseMatrixd& K,
                                  const SparseMatrixd& M, const ExportOptions& opt, double shift,
                                  bool relaxed_rigid, ExportReport& rep, const Log& say) {
  const int n = fem.structure.numDofs();
  int n_pool = opt.modes;
  if (opt.selection == ModeSelection::Participation)
    n_pool = opt.pool > 0 ? opt.pool : std::max(3 * opt.modes, opt.modes + 60);
  if (opt.selection == ModeSelection::Fmax) n_pool = 50;
  n_pool = std::min(n_pool, n - 7);
  FreeFreeModes ff;
  for (;;) {
    say("eigen-solve: " + std::to_string(n_pool) +
        " elastic modes, shift-invert at sigma = " + formatNumber(shift) + " rad^2/s^2...");
    ff = calcFreeFreeModes(fem.structure, K, M, n_pool, shift, relaxed_rigid);
    rep.eigen_seconds += ff.eigen_seconds;
    std::ostringstream os;
    os.precision(3);
    os << "eigen-solve: " << std::fixed << ff.eigen_seconds << " s, f = " << std::setprecision(5)
       << std::sqrt(ff.lambda[0]) / (2 * kPi) << " ... "
       << std::sqrt(ff.lambda[ff.lambda.size() - 1]) / (2 * kPi) << " Hz";
    say(os.str());
    if (opt.selection != ModeSelection::Fmax) break;
    if (std::sqrt(ff.lambda[ff.lambda.size() - 1]) / (2 * kPi) > opt.fmax || n_pool >= n - 7) break;
    n_pool = std::min(2 * n_pool, n - 7);
  }
  return ff;
}

/// Rigid-body energy check with the pre-stress (docs/theory.md section 5):
/// max_k ||K r_k|| / (||K||_1 ||r_k||).
double rigidResidual(const FeStructure& s, const SparseMatrixd& K, const Eigen::Vector3d& p_cm) {
  double knorm = 0;
  for (int k = 0; k < K.outerSize(); ++k) {
    double colsum = 0;
    for (SparseMatrixd::InnerIterator it(K, k); it; ++it) colsum += std::abs(it.value());
    knorm = std::max(knorm, colsum);
  }
  const Eigen::MatrixXd Rr = s.calcRigidModes(p_cm);
  double r = 0;
  for (int k = 0; k < 6; ++k) r = std::max(r, (K * Rr.col(k)).norm() / (knorm * Rr.col(k).norm()));
  return r;
}

/// Selection: indices into the candidate pool, ascending.
std::vector<int> selectModes(const ExportOptions& opt, const FreeFreeModes& ff,
                             const Eigen::MatrixXd& Fv, const Eigen::MatrixXd& Fs) {
  std::vector<int> sel;
  if (opt.selection == ModeSelection::Count) {
    for (int k = 0; k < opt.modes; ++k) sel.push_back(k);
  } else if (opt.selection == ModeSelection::Fmax) {
    for (int k = 0; k < ff.lambda.size(); ++k)
      if (std::sqrt(ff.lambda[k]) / (2 * kPi) <= opt.fmax) sel.push_back(k);
    if (sel.empty())
      throw sail::NumericalError("no elastic mode below fmax = " + formatNumber(opt.fmax) + " Hz");
  } else {
    // Static modal response per unit load, ||B_hat_k|| / omega_k^2 for the vane forces and
    // ||Q_hat_k|| / omega_k^2 for the membrane traction, each normalised by its largest value
    // over the pool (so that the vanes' boom modes are not swamped by the much larger SRP
    // resultant), ranked by the larger of the two.
    const Eigen::MatrixXd Bp = ff.phi.transpose() * Fv;
    const Eigen::MatrixXd Qp = ff.phi.transpose() * Fs;
    const int np = static_cast<int>(ff.lambda.size());
    Eigen::VectorXd sv(np), ss(np);
    for (int k = 0; k < np; ++k) {
      sv[k] = Bp.row(k).norm() / ff.lambda[k];
      ss[k] = Qp.row(k).norm() / ff.lambda[k];
    }
    const Eigen::VectorXd score = (sv / sv.maxCoeff()).cwiseMax(ss / ss.maxCoeff());
    std::vector<int> order(np);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return score[a] > score[b]; });
    sel.assign(order.begin(), order.begin() + std::min(opt.modes, np));
    std::sort(sel.begin(), sel.end());
  }
  return sel;
}

/// Inertia-relief attachment vectors of the lateral vane forces and the membrane normal
/// traction, merged with the kept modes by frequency (phi, lambda, is_corr updated).
void appendStaticCorrection(const SparseMatrixd& K, const SparseMatrixd& M, double shift,
                            const RigidBodyProperties& rb, const Eigen::MatrixXd& Fv,
                            const Eigen::MatrixXd& Fs, Eigen::MatrixXd& phi,
                            Eigen::VectorXd& lambda, std::vector<bool>& is_corr, const Log& say) {
  const int n = static_cast<int>(phi.rows());
  const int n_sel = static_cast<int>(phi.cols());
  // Load shapes: the 8 lateral vane forces and the membrane normal traction. Axial vane
  // forces and in-plane tractions would add very stiff pseudo-modes (boom axial, membrane
  // stretching) for little static deflection; they are left out on purpose.
  Eigen::MatrixXd F(n, kNumLateral + 1);
  for (int k = 0; k < kNumLateral; ++k) F.col(k) = Fv.col(kLateralColumns[k]);
  F.col(kNumLateral) = Fs.col(2);
  const Eigen::MatrixXd& Rm = rb.rigid_modes;
  F -= M * (Rm * (Rm.transpose() * F));  // inertia relief: no rigid-body work
  const SparseMatrixd A = K - shift * M;
  Eigen::SimplicialLDLT<SparseMatrixd> ldlt(A);
  if (ldlt.info() != Eigen::Success)
    throw sail::NumericalError("static correction: factorisation failed");
  // K x = F on the elastic subspace: (K - sigma M) x = F - sigma M x, iterated with the
  // rigid components projected out (contraction |sigma| / (lambda_1 - sigma) per pass).
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(n, F.cols());
  for (int it = 0; it < 6; ++it) {
    X = ldlt.solve(F - shift * (M * X));
    X -= Rm * (Rm.transpose() * (M * X));
  }
  X -= phi * (phi.transpose() * (M * X));
  X -= phi * (phi.transpose() * (M * X));
  Eigen::VectorXd lx;
  Eigen::MatrixXd Y = rayleighRitz(K, M, X, lx, 1e-6);
  Y -= phi * (phi.transpose() * (M * Y));
  Eigen::MatrixXd all(n, phi.cols() + Y.cols());
  all << phi, Y;
  Eigen::VectorXd lall(phi.cols() + Y.cols());
  lall << lambda, lx;
  std::vector<int> order(lall.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return lall[a] < lall[b]; });
  phi.resize(n, order.size());
  lambda.resize(order.size());
  is_corr.assign(order.size(), false);
  for (size_t k = 0; k < order.size(); ++k) {
    phi.col(k) = all.col(order[k]);
    lambda[k] = lall[order[k]];
    is_corr[k] = order[k] >= n_sel;
  }
  say("static correction: " + std::to_string(Y.cols()) + " attachment vectors appended");
}

/// Mass properties, frequencies, mode characters, vane matrices, R and the SRP loads.
void fillModesAndInputs(const SailFem& fem, const SparseMatrixd& M, const RigidBodyProperties& rb,
                        const Eigen::MatrixXd& phi, const Eigen::VectorXd& lambda,
                        const std::vector<bool>& is_corr,
                        const std::array<Eigen::Matrix3d, 4>& R_BK, const Eigen::MatrixXd& Fv,
                        const Eigen::MatrixXd& Fs, ModalModelData& d, ExportReport& rep) {
  const FeStructure& s = fem.structure;
  const int N = static_cast<int>(phi.cols());
  d.mass = rb.mass;
  d.inertia = rb.inertia;
  d.omega = lambda.cwiseSqrt();
  d.zeta = Eigen::VectorXd::Zero(N);
  d.mode_character.resize(N);
  rep.energy_fractions.resize(N);
  for (int k = 0; k < N; ++k) {
    rep.energy_fractions[k] = calcEnergyFractions(fem, M, phi.col(k));
    d.mode_character[k] = is_corr[k] ? "static correction" : classifyMode(rep.energy_fractions[k]);
  }
  const Eigen::Vector3d& pcm = rb.p_cm_B;
  for (int i = 0; i < kNumVanes; ++i) {
    const Eigen::Vector3d p_tip = s.position(fem.tip_node[i]) - pcm;
    d.p_tip_B.row(i) = p_tip.transpose();
    for (int c = 0; c < 3; ++c) {
      d.B_U.col(3 * i + c) = R_BK[i].col(c);
      d.B_Theta.col(3 * i + c) = p_tip.cross(R_BK[i].col(c));
    }
  }
  d.B_hat = phi.transpose() * Fv;
  d.R = calcR(selectLateralColumns(d.B_Theta, d.lateral_columns));
  d.Q_hat = phi.transpose() * Fs;
  d.area = fem.membrane_area;
  d.area_first_moment.setZero();
  for (const MembraneElement& e : s.membranes()) {
    const double A = calcCstGeometry(s.position(e.n[0]).head<2>(), s.position(e.n[1]).head<2>(),
                                     s.position(e.n[2]).head<2>())
                         .area;
    d.area_first_moment +=
        A * ((s.position(e.n[0]) + s.position(e.n[1]) + s.position(e.n[2])) / 3.0 - pcm);
  }
}

/// Output rows (hub, boom-1 tip, s1), geometry and the mesh for rendering.
void fillRowsAndMesh(const SailFem& fem, const Eigen::Vector3d& pcm, const Eigen::MatrixXd& phi,
                     ModalModelData& d) {
  const FeStructure& s = fem.structure;
  const int N = static_cast<int>(phi.cols());
  d.S_U.resize(3, N);
  d.S_Theta.resize(3, N);
  d.S_b1_tip.resize(3, N);
  d.S_s1 = Eigen::MatrixXd::Zero(3, N);
  for (int c = 0; c < 3; ++c) {
    d.S_U.row(c) = phi.row(s.dof(fem.hub_node, c));
    d.S_Theta.row(c) = phi.row(s.dof(fem.hub_node, 3 + c));
    d.S_b1_tip.row(c) = phi.row(s.dof(fem.tip_node[0], c));
    for (const auto& [node, w] : fem.probe_s1) d.S_s1.row(c) += w * phi.row(s.dof(node, c));
  }
  d.p_s1_B = fem.p_s1_B - pcm;
  d.boom_length = fem.boom_length;
  d.vane_area = fem.sail.vaneArea();
  d.nodes.resize(s.numNodes(), 3);
  d.Phi_nodes.resize(3 * s.numNodes(), N);
  for (int node = 0; node < s.numNodes(); ++node) {
    d.nodes.row(node) = (s.position(node) - pcm).transpose();
    for (int c = 0; c < 3; ++c) d.Phi_nodes.row(3 * node + c) = phi.row(s.dof(node, c));
  }
  d.triangles.resize(fem.triangles.size(), 3);
  d.triangle_quadrant.resize(fem.triangles.size());
  for (size_t t = 0; t < fem.triangles.size(); ++t) {
    for (int a = 0; a < 3; ++a) d.triangles(t, a) = fem.triangles[t][a];
    d.triangle_quadrant[t] = fem.triangle_quadrant[t];
  }
  d.boom_segments.resize(fem.boom_segments.size(), 2);
  for (size_t b = 0; b < fem.boom_segments.size(); ++b)
    for (int a = 0; a < 2; ++a) d.boom_segments(b, a) = fem.boom_segments[b][a];
}

void fillProvenance(const SailFem& fem, const ExportOptions& opt, bool tension_field, int pool,
                    double shift, ModalModelData& d) {
  const int N = static_cast<int>(d.omega.size());
  d.sail_parameters = fem.sail.source_text.empty() ? toYaml(fem.sail) : fem.sail.source_text;
  d.sail_resolved = resolvedSailYaml(fem.sail);
  d.provenance.software = std::string("sailsim fem_export ") + SAIL_VERSION;
  d.provenance.created_utc = detail::utcNow();
  d.provenance.source_file = opt.source_file.empty() ? fem.sail.source_file : opt.source_file;
  std::ostringstream os;
  os << "modes=" << N << " selection="
     << (opt.selection == ModeSelection::Count  ? "count"
         : opt.selection == ModeSelection::Fmax ? "fmax"
                                                : "participation")
     << " fmax=" << opt.fmax << " static_correction=" << (opt.static_correction ? 1 : 0)
     << " tension_field=" << (tension_field ? 1 : 0) << " pool=" << pool << " shift=" << shift;
  if (opt.membrane_one_point_mass) os << " membrane_mass=one-point";
  if (!opt.command_line.empty()) os << " command=\"" << opt.command_line << "\"";
  d.provenance.options = os.str();
}

/// Which modes each vane drives most: static modal response per unit vane force.
void rankVaneModes(const ModalModelData& d, const Eigen::VectorXd& lambda, ExportReport& rep) {
  const int N = static_cast<int>(d.omega.size());
  for (int i = 0; i < kNumVanes; ++i) {
    std::vector<int> order(N);
    std::iota(order.begin(), order.end(), 0);
    std::vector<double> sc(N);
    for (int k = 0; k < N; ++k) sc[k] = d.B_hat.block(k, 3 * i, 1, 3).norm() / lambda[k];
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return sc[a] > sc[b]; });
    for (int k = 0; k < std::min(N, 5); ++k) {
      rep.vane_top_modes[i].push_back(order[k]);
      rep.vane_top_scores[i].push_back(sc[order[k]]);
    }
  }
}

}  // namespace

SailModalExport exportSailModalModel(const SailFem& fem, const ExportOptions& opt,
                                     const std::function<void(const std::string&)>& log) {
  auto say = [&](const std::string& msg) {
    if (log) log(msg);
  };
  const auto t_start = std::chrono::steady_clock::now();
  SailModalExport ex;
  ExportReport& rep = ex.report;
  const FeStructure& s = fem.structure;
  const int n = s.numDofs();
  rep.dofs = n;
  rep.nodes = s.numNodes();
  checkExportOptions(opt, n);

  say("assembling K and M (" + std::to_string(n) + " DOFs, " + std::to_string(s.numNodes()) +
      " nodes)...");
  const auto t_asm = std::chrono::steady_clock::now();
  FeStructure::Parts parts;
  parts.tension_field = opt.tension_field || fem.sail.tension_field;
  ex.K = s.assembleStiffness(parts);
  ex.M = s.assembleMass(opt.membrane_one_point_mass);
  rep.assembly_seconds = secondsSince(t_asm);

  const double shift = exportShift(fem, opt);
  const FreeFreeModes ff =
      solveCandidateModes(fem, ex.K, ex.M, opt, shift, parts.tension_field, rep, say);
  rep.near_zero = ff.near_zero;
  rep.shift = shift;
  const RigidBodyProperties& rb = ff.rigid;
  rep.max_rigid_residual = rigidResidual(s, ex.K, rb.p_cm_B);

  std::array<Eigen::Matrix3d, 4> R_BK;
  const Eigen::MatrixXd Fv = vaneLoads(fem, R_BK);
  const Eigen::MatrixXd Fs = membraneTractionLoads(fem);
  const std::vector<int> sel = selectModes(opt, ff, Fv, Fs);
  Eigen::MatrixXd phi(n, sel.size());
  Eigen::VectorXd lambda(sel.size());
  for (size_t k = 0; k < sel.size(); ++k) {
    phi.col(k) = ff.phi.col(sel[k]);
    lambda[k] = ff.lambda[sel[k]];
  }
  std::vector<bool> is_corr(sel.size(), false);
  if (opt.static_correction)
    appendStaticCorrection(ex.K, ex.M, shift, rb, Fv, Fs, phi, lambda, is_corr, say);
  normaliseSigns(phi);
  rep.is_static_correction = is_corr;

  ModalModelData& d = ex.data;
  fillModesAndInputs(fem, ex.M, rb, phi, lambda, is_corr, R_BK, Fv, Fs, d, rep);
  fillRowsAndMesh(fem, rb.p_cm_B, phi, d);
  fillProvenance(fem, opt, parts.tension_field, static_cast<int>(ff.lambda.size()), shift, d);
  rankVaneModes(d, lambda, rep);
  validateModalModel(d, fem.sail.source_file);
  rep.total_seconds = secondsSince(t_start);
  return ex;
}

}  // namespace sail
