#pragma once
/// \file fem_eigen.h
/// Sparse generalized symmetric eigen-solve K phi = lambda M phi for the lowest modes of a
/// free-free structure: Spectra's shift-invert Lanczos with a negative shift sigma (so that
/// K - sigma M is positive definite although K is singular) on a SimplicialLDLT factorisation.
/// Kept in its own translation unit: Spectra is slow to compile.

#include <Eigen/Core>

#include "sail/fem_export/fem_structure.h"

namespace sail {

/// Eigenpairs sorted by ascending lambda.
struct EigenPairs {
  Eigen::VectorXd lambda;   ///< [rad^2/s^2] eigenvalues omega^2
  Eigen::MatrixXd vectors;  ///< (n x nev) M-orthonormal eigenvectors
  int iterations = 0;       ///< restarts used by the Lanczos solver
  double seconds = 0;       ///< [s] wall time (factorisation + iteration)
};

/// The \p nev eigenpairs nearest to \p sigma (< 0), i.e. the lowest ones. \p ncv is the
/// Lanczos subspace size (0: min(n, max(2 nev + 1, nev + 40))). Throws sail::NumericalError if
/// the factorisation fails or the solver does not converge.
EigenPairs solveLowestEigenpairs(const SparseMatrixd& K, const SparseMatrixd& M, int nev,
                                 double sigma, int ncv = 0);

}  // namespace sail
