#pragma once
/// \file frames.h
/// The body frame B and the boom-tip frames K_i of the four vanes, and the vane normal
/// (docs/theory.md sections 3 and 6, docs/frames.md). Pure functions; no Simbody.
///
/// Boom i = 1..4 points from the hub along d_1 = +B x, d_2 = +B y, d_3 = -B x, d_4 = -B y.
/// K_i x = d_i (outward), K_i z = B z, K_i y = K_i z x K_i x.

#include <Eigen/Core>

namespace sail {

/// Outward unit direction d_i of boom \p vane = 1..4 in B. Throws sail::InputError (a
/// sail::InputError) naming the value and the valid range 1..4 otherwise.
Eigen::Vector3d calcBoomDirection_B(int vane);

/// Rotation taking K_i components to B components for \p vane = 1..4: the columns are
/// (K_i x, K_i y, K_i z) in B. Throws like calcBoomDirection_B.
Eigen::Matrix3d calcR_BK(int vane);

/// The rotation of a boom-tip frame whose x axis is the boom direction \p d_B (unit, in the
/// B x-y plane): columns (d_B, z x d_B, z) with z = B z. calcR_BK(i) = calcR_BK_ofBoom(d_i).
Eigen::Matrix3d calcR_BK_ofBoom(const Eigen::Vector3d& d_B);

/// Vane normal in its boom-tip frame K: n = R1(alpha1) R2(alpha2) e3 =
/// (sin a2, -sin a1 cos a2, cos a1 cos a2), angles [rad] (docs/theory.md section 6).
Eigen::Vector3d calcVaneNormal_K(double alpha1, double alpha2);

/// The angles (alpha1, alpha2) [rad] of a vane whose normal is the unit vector \p n_K, the
/// inverse of calcVaneNormal_K: alpha1 = atan2(-n_y, n_z) in (-pi, pi], alpha2 = asin(n_x) in
/// [-pi/2, pi/2] (n_x clamped to [-1, 1] against round-off). For n_z >= 0, alpha1 is in
/// [-pi/2, pi/2], the vanes' range.
Eigen::Vector2d calcVaneAngles_K(const Eigen::Vector3d& n_K);

}  // namespace sail
