#pragma once
/// \file lateral.h
/// The lateral (control) part of the vane inputs and the matrix R of paper Eq. 19
/// (docs/theory.md sections 5 and 7). No Simbody.

#include <Eigen/Core>
#include <array>

#include "sail/geometry/constants.h"

namespace sail {

using Matrix3x12 = Eigen::Matrix<double, 3, kNumVaneForces>;
using Matrix3x8 = Eigen::Matrix<double, 3, kNumLateral>;

/// The 8 lateral columns \p columns (0-based, default kLateralColumns) of a 3 x 12 vane-input
/// matrix such as B_U or B_Theta. The indices are not checked (validateModalModel does that).
Matrix3x8 selectLateralColumns(const Matrix3x12& M,
                               const std::array<int, kNumLateral>& columns = kLateralColumns);

/// The lateral-force matrix R of Eq. 19 from the lateral part of B_Theta:
/// R = (B_Theta_l B_Theta_l^T)^-1 B_Theta_l [1/m], so that z = R^T T makes the torque T and
/// R B_Theta_l^T = 1. Throws sail::InputError (a std::invalid_argument) when B_Theta_l has a
/// non-finite entry or B_Theta_l B_Theta_l^T is singular (smallest LDLT pivot <= 1e-12 times
/// its largest entry: the lateral vane forces cannot produce torque about every axis).
Matrix3x8 calcR(const Matrix3x8& B_Theta_lateral);

}  // namespace sail
