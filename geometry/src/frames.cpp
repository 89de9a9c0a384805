#include "sail/geometry/frames.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

#include "sail/common/errors.h"
#include "sail/geometry/constants.h"

namespace sail {

Eigen::Vector3d calcBoomDirection_B(int vane) {
  if (vane < 1 || vane > kNumVanes) {
    throw InputError("calcBoomDirection_B: vane = " + std::to_string(vane) +
                     " is outside the valid range 1..4");
  }
  // d1 = +x1, d2 = +x2, d3 = -x1, d4 = -x2.
  static const double dirs[kNumVanes][2] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
  return {dirs[vane - 1][0], dirs[vane - 1][1], 0.0};
}

Eigen::Matrix3d calcR_BK_ofBoom(const Eigen::Vector3d& d_B) {
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  Eigen::Matrix3d R_BK;
  R_BK.col(0) = d_B;
  R_BK.col(1) = z.cross(d_B);
  R_BK.col(2) = z;
  return R_BK;
}

Eigen::Matrix3d calcR_BK(int vane) {
  if (vane < 1 || vane > kNumVanes) {
    throw InputError("calcR_BK: vane = " + std::to_string(vane) +
                     " is outside the valid range 1..4");
  }
  return calcR_BK_ofBoom(calcBoomDirection_B(vane));
}

Eigen::Vector3d calcVaneNormal_K(double alpha1, double alpha2) {
  return {std::sin(alpha2), -std::sin(alpha1) * std::cos(alpha2),
          std::cos(alpha1) * std::cos(alpha2)};
}

Eigen::Vector2d calcVaneAngles_K(const Eigen::Vector3d& n_K) {
  return {std::atan2(-n_K[1], n_K[2]), std::asin(std::clamp(n_K[0], -1.0, 1.0))};
}

}  // namespace sail
