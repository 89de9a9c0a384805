// Element matrices and assembly against analytic solutions (docs/theory.md section 9): free-free
// uniform beam, cantilever under axial compression (exact transcendental frequency equation,
// Euler load), uniformly pre-stressed rectangular membrane.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "sail/fem_export/fem_elements.h"
#include "sail/fem_export/fem_structure.h"
#include "sail/geometry/constants.h"
#include "scratch_dir.h"

namespace {

using sail::BeamElement;
using sail::BeamSection;
using sail::FeStructure;

BeamSection tube() {
  BeamSection s;
  s.E = 124e9;
  s.G = 124e9 / 2.6;
  s.A = 1.08e-5;
  s.Iy = s.Iz = 2.83e-7;
  s.J = 5.66e-7;
  s.rho = 1908;
  return s;
}

/// A straight beam along x1 with \p ne elements and axial force N.
FeStructure straightBeam(double L, int ne, const BeamSection& s, double N) {
  FeStructure st;
  for (int k = 0; k <= ne; ++k) st.addNode(Eigen::Vector3d(L * k / ne, 0, 0), true);
  for (int k = 0; k < ne; ++k) {
    BeamElement e;
    e.n1 = k;
    e.n2 = k + 1;
    e.section = s;
    e.axial_force = N;
    st.addBeam(e);
  }
  return st;
}

/// Generalized eigenvalues of the DOFs in \p keep (dense; independent of Spectra).
Eigen::VectorXd denseEigenvalues(const Eigen::MatrixXd& K, const Eigen::MatrixXd& M,
                                 const std::vector<int>& keep) {
  const int n = static_cast<int>(keep.size());
  Eigen::MatrixXd Kr(n, n), Mr(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      Kr(i, j) = K(keep[i], keep[j]);
      Mr(i, j) = M(keep[i], keep[j]);
    }
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(Kr, Mr);
  return es.eigenvalues();
}

std::vector<int> allDofs(int n) {
  std::vector<int> v(n);
  for (int i = 0; i < n; ++i) v[i] = i;
  return v;
}

TEST(BeamElement, MatricesSymmetricAndRigidMotionsFree) {
  const BeamSection s = tube();
  const double L = 3.5;
  const sail::Matrix12d K = sail::calcBeamStiffnessLocal(L, s);
  const sail::Matrix12d M = sail::calcBeamMassLocal(L, s);
  const sail::Matrix12d G = sail::calcBeamGeometricStiffnessLocal(L, -2.0, s);
  EXPECT_LT((K - K.transpose()).norm(), 1e-12 * K.norm());
  EXPECT_LT((M - M.transpose()).norm(), 1e-15 * M.norm());
  EXPECT_LT((G - G.transpose()).norm(), 1e-15 * G.norm());
  // Rigid translations and the rotation about x3 (v = theta x, theta_z = theta) are free of
  // elastic energy; the mass of a translation is rho A L.
  Eigen::Matrix<double, 12, 1> ty = Eigen::Matrix<double, 12, 1>::Zero();
  ty[1] = ty[7] = 1;
  EXPECT_LT((K * ty).norm(), 1e-9 * K.norm());
  EXPECT_NEAR(ty.dot(M * ty), s.rho * s.A * L, 1e-12 * s.rho * s.A * L);
  Eigen::Matrix<double, 12, 1> rz = Eigen::Matrix<double, 12, 1>::Zero();
  rz[5] = rz[11] = 1;
  rz[7] = L;
  EXPECT_LT((K * rz).norm(), 1e-9 * K.norm());
  // Moment of inertia of a rod about its end: rho A L^3 / 3 (exact with the cubic shapes).
  EXPECT_NEAR(rz.dot(M * rz), s.rho * s.A * L * L * L / 3, 1e-12 * s.rho * s.A * L * L * L);
  // Geometric stiffness of that rotation: N L theta^2 (the integral of N v'^2).
  EXPECT_NEAR(rz.dot(G * rz), -2.0 * L, 1e-12);
}

TEST(BeamElement, TransformOfBoomAlongX2) {
  const sail::Matrix12d T = sail::calcBeamTransform(
      Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 2, 0), Eigen::Vector3d::UnitZ());
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  EXPECT_TRUE(R.row(0).isApprox(Eigen::RowVector3d(0, 1, 0)));
  EXPECT_TRUE(R.row(1).isApprox(Eigen::RowVector3d(-1, 0, 0)));  // y = z x x
  EXPECT_TRUE(R.row(2).isApprox(Eigen::RowVector3d(0, 0, 1)));
  EXPECT_THROW(sail::calcBeamTransform(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 1),
                                       Eigen::Vector3d::UnitZ()),
               std::invalid_argument);
}

TEST(BeamElement, FreeFreeUniformBeamFrequencies) {
  // omega_n = (beta_n L)^2 sqrt(E I / (rho A L^4)); each appears twice (two equal bending
  // planes). Torsion and axial modes of this slender tube are far higher.
  const BeamSection s = tube();
  const double L = 106.066;
  const FeStructure st = straightBeam(L, 40, s, 0.0);
  const Eigen::MatrixXd K = st.assembleStiffness();
  const Eigen::MatrixXd M = st.assembleMass();
  const Eigen::VectorXd lam = denseEigenvalues(K, M, allDofs(st.numDofs()));
  for (int k = 0; k < 6; ++k) EXPECT_LT(std::abs(lam[k]), 1e-8 * lam[6]) << k;
  const double betaL[4] = {4.730040745, 7.853204624, 10.995607838, 14.137165491};
  for (int n = 0; n < 4; ++n) {
    const double w = betaL[n] * betaL[n] * std::sqrt(s.E * s.Iz / (s.rho * s.A * std::pow(L, 4)));
    for (int p = 0; p < 2; ++p) {
      const double wf = std::sqrt(lam[6 + 2 * n + p]);
      EXPECT_NEAR(wf / w, 1.0, 2e-5) << "mode " << n + 1 << " plane " << p;
    }
  }
}

/// Exact first frequency of a cantilever under end compression P (fixed direction): the
/// root of the 2 x 2 determinant of w = C1 cosh ax + C2 sinh ax + C3 cos bx + C4 sin bx with
/// w(0) = w'(0) = 0, w''(L) = 0, EI w'''(L) + P w'(L) = 0.
double cantileverDeterminant(double omega, double L, const BeamSection& s, double P) {
  const double p = P / (s.E * s.Iz), q = s.rho * s.A * omega * omega / (s.E * s.Iz);
  const double r = std::sqrt(p * p + 4 * q);
  const double a = std::sqrt(0.5 * (r - p)), b = std::sqrt(0.5 * (r + p));
  const double ch = std::cosh(a * L), sh = std::sinh(a * L), cs = std::cos(b * L),
               sn = std::sin(b * L);
  const double a11 = a * a * ch + b * b * cs, a12 = a * a * sh + a * b * sn;
  const double A3 = a * a * a + p * a, B3 = b * b * b - p * b;
  const double a21 = A3 * sh - B3 * sn, a22 = A3 * ch + B3 * (a / b) * cs;
  return a11 * a22 - a12 * a21;
}

double exactCantileverOmega(double L, const BeamSection& s, double P, double w_hi) {
  // First sign change scanning up from 0, then bisection.
  const int steps = 4000;
  double lo = 1e-9 * w_hi, flo = cantileverDeterminant(lo, L, s, P);
  for (int i = 1; i <= steps; ++i) {
    const double hi = w_hi * i / steps, fhi = cantileverDeterminant(hi, L, s, P);
    if ((flo < 0) != (fhi < 0)) {
      double a = lo, b = hi, fa = flo;
      for (int it = 0; it < 200; ++it) {
        const double m = 0.5 * (a + b), fm = cantileverDeterminant(m, L, s, P);
        if ((fm < 0) == (fa < 0)) {
          a = m;
          fa = fm;
        } else {
          b = m;
        }
      }
      return 0.5 * (a + b);
    }
    lo = hi;
    flo = fhi;
  }
  return -1;
}

TEST(BeamElement, CantileverUnderCompressionTowardsEulerLoad) {
  const BeamSection s = tube();
  const double L = 106.066;
  const double Pcr = sail::kPi * sail::kPi * s.E * s.Iz / (4 * L * L);  // free-tip Euler load
  const int ne = 20;
  auto firstOmega = [&](double P) {
    const FeStructure st = straightBeam(L, ne, s, -P);
    std::vector<int> keep;
    for (int d = 6; d < st.numDofs(); ++d) keep.push_back(d);  // node 0 clamped
    return std::sqrt(denseEigenvalues(st.assembleStiffness(), st.assembleMass(), keep)[0]);
  };
  const double w0 = firstOmega(0.0);
  const double w0_exact =
      1.875104069 * 1.875104069 * std::sqrt(s.E * s.Iz / (s.rho * s.A * std::pow(L, 4)));
  EXPECT_NEAR(w0 / w0_exact, 1.0, 1e-6);
  double prev = w0;
  for (double ratio : {0.25, 0.5, 0.75, 0.9, 0.99}) {
    const double w = firstOmega(ratio * Pcr);
    const double we = exactCantileverOmega(L, s, ratio * Pcr, 1.2 * w0);
    ASSERT_GT(we, 0) << ratio;
    EXPECT_NEAR(w / we, 1.0, 1e-4) << "P/Pcr = " << ratio;
    EXPECT_LT(w, prev) << "frequency must fall with compression";
    prev = w;
  }
  EXPECT_LT(firstOmega(0.99 * Pcr), 0.15 * w0);
  // Buckling: K_E + K_G(-P) loses definiteness at the Euler load (FE value within 1e-6).
  const FeStructure e0 = straightBeam(L, ne, s, 0.0), e1 = straightBeam(L, ne, s, -1.0);
  FeStructure::Parts ke{true, false, false}, kg{false, true, false};
  std::vector<int> keep;
  for (int d = 6; d < e0.numDofs(); ++d) keep.push_back(d);
  const Eigen::MatrixXd KE = e0.assembleStiffness(ke), KG = e1.assembleStiffness(kg);
  // K_E x = P (-K_G1) x, -K_G1 positive semi-definite: use K_E as the "mass".
  const Eigen::VectorXd mu = denseEigenvalues(-KG, KE, keep);  // mu = 1 / P
  EXPECT_NEAR(1.0 / mu.maxCoeff() / Pcr, 1.0, 1e-6);
}

TEST(MembraneElement, CstBasics) {
  const sail::CstGeometry g = sail::calcCstGeometry({0, 0}, {2, 0}, {0, 1});
  EXPECT_DOUBLE_EQ(g.area, 1.0);
  EXPECT_LT(g.grad.rowwise().sum().norm(), 1e-15);  // partition of unity
  EXPECT_THROW(sail::calcCstGeometry({0, 0}, {0, 1}, {2, 0}), std::invalid_argument);  // clockwise
  // Uniform strain: u = 1e-3 x gives sigma_xx = E/(1-nu^2) 1e-3, sigma_yy = nu sigma_xx.
  Eigen::Matrix<double, 6, 1> u;
  u << 0, 0, 2e-3, 0, 0, 0;
  const Eigen::Vector3d sig = sail::calcPlaneStressD(1e9, 0.3) * sail::calcCstB(g) * u;
  EXPECT_NEAR(sig[0], 1e9 / (1 - 0.09) * 1e-3, 1e-6);
  EXPECT_NEAR(sig[1], 0.3 * sig[0], 1e-6);
  EXPECT_NEAR(sig[2], 0, 1e-9);
  // Consistent mass integrates a translation exactly: rho t A.
  EXPECT_NEAR(sail::calcCstMass(g, 1500, 1e-3).sum(), 1.5, 1e-12);
  // von Mises of uniaxial stress; tension field of pure shear keeps the tensile part only.
  Eigen::Matrix2d s1;
  s1 << 5, 0, 0, 0;
  EXPECT_DOUBLE_EQ(sail::calcVonMises(s1), 5);
  Eigen::Matrix2d shear;
  shear << 0, 2, 2, 0;
  const Eigen::Matrix2d tf = sail::calcTensionFieldStress(shear);
  Eigen::Matrix2d expect;
  expect << 1, 1, 1, 1;
  EXPECT_LT((tf - expect).norm(), 1e-12);
}

/// Out-of-plane frequencies of a rectangular membrane a x b under uniform tension sigma,
/// fixed edges, nx x ny cells split along one diagonal.
Eigen::VectorXd rectangularMembrane(double a, double b, int nx, int ny, double sigma, double rho,
                                    double t) {
  FeStructure st;
  auto id = [&](int i, int j) { return i * (ny + 1) + j; };
  for (int i = 0; i <= nx; ++i)
    for (int j = 0; j <= ny; ++j) st.addNode(Eigen::Vector3d(a * i / nx, b * j / ny, 0), false);
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      sail::MembraneElement e;
      e.E = 1e9;
      e.nu = 0.3;
      e.t = t;
      e.rho = rho;
      e.sigma0 = sigma * Eigen::Matrix2d::Identity();
      e.n[0] = id(i, j);
      e.n[1] = id(i + 1, j);
      e.n[2] = id(i + 1, j + 1);
      st.addMembrane(e);
      e.n[0] = id(i, j);
      e.n[1] = id(i + 1, j + 1);
      e.n[2] = id(i, j + 1);
      st.addMembrane(e);
    }
  std::vector<int> keep;  // out-of-plane DOFs of interior nodes
  for (int i = 1; i < nx; ++i)
    for (int j = 1; j < ny; ++j) keep.push_back(st.dof(id(i, j), 2));
  return denseEigenvalues(st.assembleStiffness(), st.assembleMass(), keep).cwiseSqrt();
}

TEST(MembraneElement, PrestressedRectangleFrequencies) {
  // omega_mn = pi sqrt(sigma / rho) sqrt((m/a)^2 + (n/b)^2) (docs/theory.md section 9).
  const double a = 2.0, b = 1.0, sigma = 6895.0, rho = 1572.0, t = 2.5e-6;
  std::vector<double> exact;
  for (int m = 1; m <= 6; ++m)
    for (int n = 1; n <= 4; ++n)
      exact.push_back(sail::kPi * std::sqrt(sigma / rho) *
                      std::sqrt(std::pow(m / a, 2) + std::pow(n / b, 2)));
  std::sort(exact.begin(), exact.end());
  const Eigen::VectorXd coarse = rectangularMembrane(a, b, 20, 10, sigma, rho, t);
  const Eigen::VectorXd fine = rectangularMembrane(a, b, 40, 20, sigma, rho, t);
  for (int k = 0; k < 4; ++k) {
    const double ec = std::abs(coarse[k] / exact[k] - 1), ef = std::abs(fine[k] / exact[k] - 1);
    EXPECT_LT(ef, 5e-3) << "mode " << k + 1;
    EXPECT_LT(ef, 0.35 * ec) << "mode " << k + 1 << ": second-order convergence expected";
    EXPECT_GT(fine[k], exact[k]) << "compatible elements bound from above";
  }
}

TEST(FeStructure, SharedNodeTranslationsAndRigidModes) {
  // A membrane triangle whose corners are beam nodes uses only their translations.
  FeStructure st;
  const int n0 = st.addNode({0, 0, 0}, true), n1 = st.addNode({1, 0, 0}, true),
            n2 = st.addNode({0, 1, 0}, false);
  sail::MembraneElement e;
  e.n[0] = n0;
  e.n[1] = n1;
  e.n[2] = n2;
  e.E = 1e9;
  e.nu = 0.3;
  e.t = 1e-3;
  e.rho = 1000;
  e.sigma0 = 10 * Eigen::Matrix2d::Identity();
  st.addMembrane(e);
  EXPECT_EQ(st.numDofs(), 15);
  const Eigen::MatrixXd K = st.assembleStiffness(), M = st.assembleMass();
  for (int c = 3; c < 6; ++c) {
    EXPECT_EQ(K.row(st.dof(n0, c)).norm(), 0.0);
    EXPECT_EQ(M.row(st.dof(n1, c)).norm(), 0.0);
  }
  const Eigen::MatrixXd R = st.calcRigidModes(Eigen::Vector3d(0.3, 0.3, 0));
  // Translations: K r = 0 exactly, and the mass is rho t A.
  for (int k = 0; k < 3; ++k) EXPECT_LT((K * R.col(k)).norm(), 1e-12 * K.norm());
  EXPECT_NEAR(R.col(0).dot(M * R.col(0)), 1000 * 1e-3 * 0.5, 1e-12);
  EXPECT_THROW(st.addBeam(BeamElement{n0, n2, tube(), 0.0, Eigen::Vector3d::UnitZ()}),
               std::invalid_argument);
}

TEST(FeStructure, MatrixMarketRoundTrip) {
  const FeStructure st = straightBeam(2.0, 3, tube(), -1.0);
  const sail::SparseMatrixd K = st.assembleStiffness();
  const std::string path = sail::test::scratchFile("K.mtx");
  sail::writeMatrixMarket(K, path);
  std::ifstream in(path);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "%%MatrixMarket matrix coordinate real symmetric");
  long rows = 0, cols = 0, nnz = 0;
  in >> rows >> cols >> nnz;
  EXPECT_EQ(rows, st.numDofs());
  EXPECT_EQ(cols, st.numDofs());
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(rows, cols);
  for (long k = 0; k < nnz; ++k) {
    long i = 0, j = 0;
    double v = 0;
    in >> i >> j >> v;
    ASSERT_GE(i, j) << "lower triangle only";
    A(i - 1, j - 1) = v;
    A(j - 1, i - 1) = v;
  }
  EXPECT_LT((A - Eigen::MatrixXd(K)).cwiseAbs().maxCoeff(),
            1e-15 * Eigen::MatrixXd(K).cwiseAbs().maxCoeff());
  in.close();
  std::remove(path.c_str());
  EXPECT_THROW(sail::writeMatrixMarket(K, "/nonexistent/dir/K.mtx"), std::runtime_error);
}

}  // namespace
