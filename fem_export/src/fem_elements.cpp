#include "sail/fem_export/fem_elements.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

#include "sail/common/errors.h"

namespace sail {

namespace {

// The x-z bending plane uses theta_y = -dw/dx, so its matrices are those of the x-y plane
// with the signs of the rotation rows and columns flipped (S = diag(1, -1, 1, -1)).
using Matrix4d = Eigen::Matrix4d;

Matrix4d flipXZ(const Matrix4d& m) {
  const Eigen::Vector4d s(1, -1, 1, -1);
  return s.asDiagonal() * m * s.asDiagonal();
}

/// Scatter a 4x4 plane matrix on (v1, r1, v2, r2) into the 12x12 local matrix.
void addPlane(Matrix12d& K, const Matrix4d& m, int v, int r) {
  const int idx[4] = {v, r, 6 + v, 6 + r};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) K(idx[i], idx[j]) += m(i, j);
}

void addBar(Matrix12d& K, double k11, double k12, int dof) {
  K(dof, dof) += k11;
  K(dof + 6, dof + 6) += k11;
  K(dof, dof + 6) += k12;
  K(dof + 6, dof) += k12;
}

}  // namespace

Matrix12d calcBeamStiffnessLocal(double L, const BeamSection& s) {
  Matrix12d K = Matrix12d::Zero();
  addBar(K, s.E * s.A / L, -s.E * s.A / L, 0);
  addBar(K, s.G * s.J / L, -s.G * s.J / L, 3);
  Matrix4d b;
  b << 12, 6 * L, -12, 6 * L,               //
      6 * L, 4 * L * L, -6 * L, 2 * L * L,  //
      -12, -6 * L, 12, -6 * L,              //
      6 * L, 2 * L * L, -6 * L, 4 * L * L;
  b /= L * L * L;
  addPlane(K, s.E * s.Iz * b, 1, 5);
  addPlane(K, s.E * s.Iy * flipXZ(b), 2, 4);
  return K;
}

Matrix12d calcBeamMassLocal(double L, const BeamSection& s) {
  Matrix12d M = Matrix12d::Zero();
  const double m = s.rho * s.A * L;
  addBar(M, m / 3.0, m / 6.0, 0);
  const double mt = s.rho * s.polar() * L;
  addBar(M, mt / 3.0, mt / 6.0, 3);
  Matrix4d b;
  b << 156, 22 * L, 54, -13 * L,              //
      22 * L, 4 * L * L, 13 * L, -3 * L * L,  //
      54, 13 * L, 156, -22 * L,               //
      -13 * L, -3 * L * L, -22 * L, 4 * L * L;
  b *= m / 420.0;
  addPlane(M, b, 1, 5);
  addPlane(M, flipXZ(b), 2, 4);
  return M;
}

Matrix12d calcBeamGeometricStiffnessLocal(double L, double N, const BeamSection& s) {
  Matrix12d K = Matrix12d::Zero();
  Matrix4d b;
  b << 36, 3 * L, -36, 3 * L,            //
      3 * L, 4 * L * L, -3 * L, -L * L,  //
      -36, -3 * L, 36, -3 * L,           //
      3 * L, -L * L, -3 * L, 4 * L * L;
  b *= N / (30.0 * L);
  addPlane(K, b, 1, 5);
  addPlane(K, flipXZ(b), 2, 4);
  const double kt = N * s.polar() / (s.A * L);
  addBar(K, kt, -kt, 3);
  return K;
}

Matrix12d calcBeamTransform(const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                            const Eigen::Vector3d& z_hint) {
  const Eigen::Vector3d d = p2 - p1;
  const double L = d.norm();
  if (!(L > 0)) throw sail::InputError("calcBeamTransform: zero-length beam element");
  const Eigen::Vector3d x = d / L;
  Eigen::Vector3d z = z_hint - z_hint.dot(x) * x;
  if (z.norm() < 1e-9 * z_hint.norm() || z_hint.norm() == 0)
    throw sail::InputError("calcBeamTransform: z hint parallel to the element axis");
  z.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R.row(0) = x.transpose();
  R.row(1) = y.transpose();
  R.row(2) = z.transpose();
  Matrix12d T = Matrix12d::Zero();
  for (int b = 0; b < 4; ++b) T.block<3, 3>(3 * b, 3 * b) = R;
  return T;
}

CstGeometry calcCstGeometry(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1,
                            const Eigen::Vector2d& p2) {
  CstGeometry g;
  const double twoA = (p1.x() - p0.x()) * (p2.y() - p0.y()) - (p2.x() - p0.x()) * (p1.y() - p0.y());
  const double scale = (p1 - p0).squaredNorm() + (p2 - p0).squaredNorm();
  if (!(twoA > 1e-12 * scale))
    throw sail::InputError("calcCstGeometry: degenerate or clockwise triangle (2A = " +
                           sail::formatNumber(twoA) + " m^2)");
  g.area = 0.5 * twoA;
  const Eigen::Vector2d p[3] = {p0, p1, p2};
  for (int a = 0; a < 3; ++a) {
    const Eigen::Vector2d& pj = p[(a + 1) % 3];
    const Eigen::Vector2d& pk = p[(a + 2) % 3];
    g.grad(0, a) = (pj.y() - pk.y()) / twoA;
    g.grad(1, a) = (pk.x() - pj.x()) / twoA;
  }
  return g;
}

Eigen::Matrix3d calcPlaneStressD(double E, double nu) {
  Eigen::Matrix3d D;
  D << 1, nu, 0, nu, 1, 0, 0, 0, 0.5 * (1 - nu);
  return D * (E / (1 - nu * nu));
}

Eigen::Matrix<double, 3, 6> calcCstB(const CstGeometry& g) {
  Eigen::Matrix<double, 3, 6> B = Eigen::Matrix<double, 3, 6>::Zero();
  for (int a = 0; a < 3; ++a) {
    B(0, 2 * a) = g.grad(0, a);
    B(1, 2 * a + 1) = g.grad(1, a);
    B(2, 2 * a) = g.grad(1, a);
    B(2, 2 * a + 1) = g.grad(0, a);
  }
  return B;
}

Matrix6d calcCstStiffness(const CstGeometry& g, double E, double nu, double t) {
  const auto B = calcCstB(g);
  return t * g.area * B.transpose() * calcPlaneStressD(E, nu) * B;
}

Eigen::Matrix3d calcCstMass(const CstGeometry& g, double rho, double t) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Constant(1.0);
  m.diagonal().setConstant(2.0);
  return m * (rho * t * g.area / 12.0);
}

Eigen::Matrix3d calcCstGeometricStiffness(const CstGeometry& g, double t,
                                          const Eigen::Matrix2d& sigma0) {
  return t * g.area * g.grad.transpose() * sigma0 * g.grad;
}

double calcVonMises(const Eigen::Matrix2d& s) {
  const double sx = s(0, 0), sy = s(1, 1), txy = 0.5 * (s(0, 1) + s(1, 0));
  return std::sqrt(sx * sx - sx * sy + sy * sy + 3 * txy * txy);
}

Eigen::Matrix2d calcTensionFieldStress(const Eigen::Matrix2d& sigma) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(0.5 * (sigma + sigma.transpose()));
  Eigen::Vector2d l = es.eigenvalues().cwiseMax(0.0);
  return es.eigenvectors() * l.asDiagonal() * es.eigenvectors().transpose();
}

Matrix6d calcCableStiffness(double L, double EA, double N, const Eigen::Vector3d& e,
                            bool transverse_only) {
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d k =
      EA / L * e * e.transpose() + N / L * (transverse_only ? I - e * e.transpose() : I);
  Matrix6d K;
  K << k, -k, -k, k;
  return K;
}

Matrix6d calcCableMass(double L, double mu) {
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  Matrix6d M;
  M << 2 * I, I, I, 2 * I;
  return mu * L / 6.0 * M;
}

}  // namespace sail
