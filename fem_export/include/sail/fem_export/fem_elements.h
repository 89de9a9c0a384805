#pragma once
/// \file fem_elements.h
/// Element matrices of the sail model (docs/theory.md section 5): the 3-D Euler-Bernoulli frame
/// element (12 DOF) with consistent mass and the geometric stiffness of its axial force, and
/// the constant-strain membrane triangle (CST) with consistent mass and pre-stress stiffness.
///
/// Beam DOF order per node: (u_x, u_y, u_z, theta_x, theta_y, theta_z) in the element's local
/// frame (x along the element, node 1 to node 2); nodes 1 then 2.

#include <Eigen/Core>

namespace sail {

using Matrix12d = Eigen::Matrix<double, 12, 12>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// Section and material of a beam element.
struct BeamSection {
  double E = 0;    ///< [Pa] Young's modulus
  double G = 0;    ///< [Pa] shear modulus
  double A = 0;    ///< [m^2] area
  double Iy = 0;   ///< [m^4] second moment about local y (bending in the x-z plane)
  double Iz = 0;   ///< [m^4] second moment about local z (bending in the x-y plane)
  double J = 0;    ///< [m^4] torsion constant
  double rho = 0;  ///< [kg/m^3] density
  /// [m^4] polar second moment Iy + Iz, used for the torsional mass and geometric terms.
  double polar() const { return Iy + Iz; }
};

/// Elastic stiffness in local coordinates [N/m, N, N m].
Matrix12d calcBeamStiffnessLocal(double L, const BeamSection& s);
/// Consistent mass in local coordinates (translational inertia of the cubic/linear shape
/// functions, torsional inertia rho*Ip; no bending rotary inertia, Euler-Bernoulli) [kg, kg m,
/// kg m^2].
Matrix12d calcBeamMassLocal(double L, const BeamSection& s);
/// Geometric stiffness of the axial force \p N [N] (tension > 0): the consistent
/// N/(30L)[36 3L ...] matrices for both bending planes plus the torsional term N*Ip/(A*L).
Matrix12d calcBeamGeometricStiffnessLocal(double L, double N, const BeamSection& s);
/// Rotation T with u_local = T u_global: blockdiag(R, R, R, R), rows of R = local x, y, z.
/// Local x = (p2 - p1)/|p2 - p1|; local z = \p z_hint made orthogonal to x; y = z cross x.
Matrix12d calcBeamTransform(const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                            const Eigen::Vector3d& z_hint);

/// Pre-tensioned cable (truss) element between two translation-only nodes, DOF order
/// (u1 x, y, z, u2 x, y, z) in global axes. Stiffness: axial E A / L along the unit vector
/// \p e (node 1 to node 2) plus the geometric stiffness (N / L) [I -I; -I I] of the tension N
/// [N] (all three components, the same Green-Lagrange form as the membrane's K_sigma, so a
/// taut string's transverse stiffness is N / L) [N/m]. \p transverse_only: the geometric part
/// (N / L) (I - e e^T) of a cord that slides along its nodes (its length change, not the
/// stretch of a material line, is what the tension works on).
Matrix6d calcCableStiffness(double L, double EA, double N, const Eigen::Vector3d& e,
                            bool transverse_only = false);
/// Consistent mass of a cable of \p mu [kg/m]: mu L / 6 [2 I, I; I, 2 I] [kg].
Matrix6d calcCableMass(double L, double mu);

/// Geometry of a CST in the x1-x2 plane.
struct CstGeometry {
  double area = 0;                   ///< [m^2] (> 0 for counter-clockwise nodes)
  Eigen::Matrix<double, 2, 3> grad;  ///< [1/m] shape-function gradients: grad(i, a) = dN_a/dx_i
};

/// Area and gradients of the triangle (x_a, y_a), a = 0..2. Throws sail::InputError if
/// the triangle is degenerate or clockwise.
CstGeometry calcCstGeometry(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1,
                            const Eigen::Vector2d& p2);
/// Plane-stress elasticity matrix D (Voigt: xx, yy, xy engineering shear) [Pa].
Eigen::Matrix3d calcPlaneStressD(double E, double nu);
/// Strain-displacement matrix B (3 x 6) on (u1 v1 u2 v2 u3 v3) [1/m].
Eigen::Matrix<double, 3, 6> calcCstB(const CstGeometry& g);
/// In-plane stiffness t A B^T D B (6 x 6) on (u1 v1 u2 v2 u3 v3) [N/m].
Matrix6d calcCstStiffness(const CstGeometry& g, double E, double nu, double t);
/// Consistent mass of one translation component: rho t A / 12 [[2 1 1],[1 2 1],[1 1 2]] [kg].
Eigen::Matrix3d calcCstMass(const CstGeometry& g, double rho, double t);
/// Pre-stress stiffness of one translation component: K_sigma = t A G^T sigma0 G [N/m]
/// (docs/theory.md section 5), sigma0 the 2 x 2 in-plane stress [Pa].
Eigen::Matrix3d calcCstGeometricStiffness(const CstGeometry& g, double t,
                                          const Eigen::Matrix2d& sigma0);
/// Plane-stress von Mises value of a 2 x 2 stress [Pa].
double calcVonMises(const Eigen::Matrix2d& sigma);
/// The stress with its compressive principal part removed (tension-field theory) [Pa].
Eigen::Matrix2d calcTensionFieldStress(const Eigen::Matrix2d& sigma);

}  // namespace sail
