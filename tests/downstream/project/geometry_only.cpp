// Links the installed geometry core alone (sail::geometry: Eigen and sail::common, no Simbody,
// no HDF5) and includes the former plugin header sail/srp.h through its forwarding header.
// Exit code 0 when the K frame of vane 2, the vane normal at (pi/2, 0) and R of point vanes at
// L = 2 m (R B_Theta_l^T = 1) come out as docs/theory.md section 3 writes them.
#include <sail/geometry/lateral.h>
#include <sail/srp.h>

#include <Eigen/Geometry>
#include <cmath>
#include <iostream>

int main() try {
  Eigen::Matrix3d R2;
  R2 << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  const bool frameOk = (sail::calcR_BK(2) - R2).norm() == 0.0;
  const bool normalOk =
      (sail::calcVaneNormal_K(sail::kPi / 2, 0) - Eigen::Vector3d(0, -1, 0)).norm() < 1e-15;
  sail::Matrix3x12 B_Theta;
  for (int i = 1; i <= sail::kNumVanes; ++i)
    for (int c = 0; c < 3; ++c)
      B_Theta.col(3 * (i - 1) + c) =
          (2.0 * sail::calcBoomDirection_B(i)).cross(sail::calcR_BK(i).col(c));
  const sail::Matrix3x8 Bl = sail::selectLateralColumns(B_Theta);
  const double err = (sail::calcR(Bl) * Bl.transpose() - Eigen::Matrix3d::Identity()).norm();
  std::cout << "geometry: K frame " << frameOk << ", normal " << normalOk
            << ", |R B^T - 1| = " << err << '\n';
  return frameOk && normalOk && err < 1e-14 ? 0 : 1;
} catch (const std::exception& e) {
  std::cerr << "downstream_geometry_only: " << e.what() << '\n';
  return 1;
}
