#include "sail/geometry/lateral.h"

#include <Eigen/Cholesky>

#include "sail/common/errors.h"

namespace sail {

Matrix3x8 selectLateralColumns(const Matrix3x12& M, const std::array<int, kNumLateral>& columns) {
  Matrix3x8 out;
  for (int j = 0; j < kNumLateral; ++j) out.col(j) = M.col(columns[static_cast<std::size_t>(j)]);
  return out;
}

Matrix3x8 calcR(const Matrix3x8& B_Theta_lateral) {
  const Eigen::Matrix3d G = B_Theta_lateral * B_Theta_lateral.transpose();
  // G is symmetric positive semi-definite; it is singular when the lateral vane forces cannot
  // produce torque about some axis, and then Eq. 19 has no solution.
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(G);
  const double scale = G.cwiseAbs().maxCoeff();
  const Eigen::Vector3d d = ldlt.vectorD();
  if (!(scale > 0) || ldlt.info() != Eigen::Success || !(d.minCoeff() > 1e-12 * scale) ||
      !B_Theta_lateral.allFinite()) {
    throw InputError(
        "calcR: B_Theta_lateral * B_Theta_lateral^T is singular or not finite (the lateral vane "
        "forces cannot produce torque about every axis), got smallest pivot " +
        formatNumber(d.minCoeff()) + ", expected > 1e-12 * " + formatNumber(scale));
  }
  return ldlt.solve(B_Theta_lateral);
}

}  // namespace sail
