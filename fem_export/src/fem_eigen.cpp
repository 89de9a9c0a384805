#include "sail/fem_export/fem_eigen.h"

#include <Spectra/MatOp/SparseSymMatProd.h>
#include <Spectra/SymGEigsShiftSolver.h>

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <chrono>
#include <numeric>
#include <stdexcept>
#include <string>

#include "sail/common/errors.h"

namespace sail {

namespace {

/// y = (K - sigma M)^-1 x on a sparse LDL^T factorisation (the interface Spectra's
/// shift-invert mode requires; about 20 % faster than its SparseLU default, measured).
class LdltShiftInvert {
 public:
  using Scalar = double;
  LdltShiftInvert(const SparseMatrixd& K, const SparseMatrixd& M) : K_(K), M_(M) {}
  Eigen::Index rows() const { return K_.rows(); }
  Eigen::Index cols() const { return K_.cols(); }
  void set_shift(const Scalar& sigma) {
    const SparseMatrixd A = K_ - sigma * M_;
    ldlt_.compute(A);
    if (ldlt_.info() != Eigen::Success)
      throw NumericalError("eigen-solve: LDL^T factorisation of K - sigma M failed (sigma = " +
                           formatNumber(sigma) + ")");
    const Eigen::VectorXd d = ldlt_.vectorD();
    if ((d.array() <= 0).any())
      throw NumericalError("eigen-solve: K - sigma M is not positive definite (sigma = " +
                           formatNumber(sigma) + "); is K indefinite?");
  }
  void perform_op(const Scalar* x_in, Scalar* y_out) const {
    Eigen::Map<const Eigen::VectorXd> x(x_in, rows());
    Eigen::Map<Eigen::VectorXd> y(y_out, rows());
    y.noalias() = ldlt_.solve(x);
  }

 private:
  const SparseMatrixd& K_;
  const SparseMatrixd& M_;
  Eigen::SimplicialLDLT<SparseMatrixd, Eigen::Lower> ldlt_;
};

}  // namespace

EigenPairs solveLowestEigenpairs(const SparseMatrixd& K, const SparseMatrixd& M, int nev,
                                 double sigma, int ncv) {
  const auto t0 = std::chrono::steady_clock::now();
  const int n = static_cast<int>(K.rows());
  if (K.cols() != n || M.rows() != n || M.cols() != n)
    throw sail::InputError("eigen-solve: K and M must be square and of the same size");
  if (!(sigma < 0)) throw sail::InputError("eigen-solve: the shift must be negative");
  if (nev < 1 || nev >= n)
    throw sail::InputError("eigen-solve: number of modes " + std::to_string(nev) +
                           " out of range [1, " + std::to_string(n - 1) + "]");
  if (ncv <= 0) ncv = std::max(2 * nev + 1, nev + 40);
  ncv = std::min(ncv, n);
  LdltShiftInvert op(K, M);
  Spectra::SparseSymMatProd<double> bop(M);
  Spectra::SymGEigsShiftSolver<LdltShiftInvert, Spectra::SparseSymMatProd<double>,
                               Spectra::GEigsMode::ShiftInvert>
      solver(op, bop, nev, ncv, sigma);
  solver.init();
  solver.compute(Spectra::SortRule::LargestMagn, 1000, 1e-12);
  if (solver.info() != Spectra::CompInfo::Successful)
    throw NumericalError("eigen-solve: Spectra did not converge for " + std::to_string(nev) +
                         " modes (" + std::to_string(solver.num_iterations()) + " restarts)");
  const Eigen::VectorXd lam = solver.eigenvalues();
  const Eigen::MatrixXd vec = solver.eigenvectors();
  std::vector<int> order(lam.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return lam[a] < lam[b]; });
  EigenPairs out;
  out.lambda.resize(lam.size());
  out.vectors.resize(n, lam.size());
  for (size_t k = 0; k < order.size(); ++k) {
    out.lambda[k] = lam[order[k]];
    out.vectors.col(k) = vec.col(order[k]);
  }
  out.iterations = static_cast<int>(solver.num_iterations());
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace sail
