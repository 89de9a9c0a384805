// Tests of sail/geometry/frames.h and lateral.h: the boom-tip frames against matrices written
// out by hand from docs/theory.md section 3, the vane normal against an explicit rotation
// product and known angles, and R of Eq. 19 against its closed form for point vanes, with the
// singularity check.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "sail/common/errors.h"
#include "sail/geometry/constants.h"
#include "sail/geometry/frames.h"
#include "sail/geometry/lateral.h"

namespace sail {
namespace {

using testing::HasSubstr;

TEST(BoomFrames, MatchHandWrittenMatrices) {
  // Columns (K x, K y, K z) in B: K x = d_i outward, K z = B z, K y = z x d_i.
  Eigen::Matrix3d expected[4];
  expected[0] << 1, 0, 0,  //
      0, 1, 0,             //
      0, 0, 1;
  expected[1] << 0, -1, 0,  //
      1, 0, 0,              //
      0, 0, 1;
  expected[2] << -1, 0, 0,  //
      0, -1, 0,             //
      0, 0, 1;
  expected[3] << 0, 1, 0,  //
      -1, 0, 0,            //
      0, 0, 1;
  for (int i = 1; i <= kNumVanes; ++i) {
    EXPECT_EQ(calcR_BK(i), expected[i - 1]) << "vane " << i;
    EXPECT_EQ(calcBoomDirection_B(i), expected[i - 1].col(0)) << "vane " << i;
    EXPECT_EQ(calcR_BK_ofBoom(calcBoomDirection_B(i)), calcR_BK(i)) << "vane " << i;
  }
}

TEST(BoomFrames, OrthonormalRightHandedQuarterTurnsAboutZ) {
  for (int i = 1; i <= kNumVanes; ++i) {
    const Eigen::Matrix3d R = calcR_BK(i);
    EXPECT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-15);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-15);
    // K_i is K_1 turned by (i - 1) quarter turns about B z.
    const Eigen::Matrix3d Rz =
        Eigen::AngleAxisd((i - 1) * kPi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    EXPECT_NEAR((R - Rz).norm(), 0.0, 1e-15) << "vane " << i;
  }
}

TEST(BoomFrames, RejectVaneOutsideOneToFour) {
  for (int bad : {0, 5, -1}) {
    EXPECT_THAT([&] { calcR_BK(bad); },
                testing::ThrowsMessage<InputError>(HasSubstr("valid range 1..4")));
    EXPECT_THAT([&] { calcBoomDirection_B(bad); },
                testing::ThrowsMessage<InputError>(HasSubstr("vane = " + std::to_string(bad))));
  }
}

TEST(VaneNormal, KnownAngles) {
  const double h = kPi / 2;
  EXPECT_NEAR((calcVaneNormal_K(0, 0) - Eigen::Vector3d(0, 0, 1)).norm(), 0.0, 1e-16);
  EXPECT_NEAR((calcVaneNormal_K(h, 0) - Eigen::Vector3d(0, -1, 0)).norm(), 0.0, 1e-16);
  EXPECT_NEAR((calcVaneNormal_K(-h, 0) - Eigen::Vector3d(0, 1, 0)).norm(), 0.0, 1e-16);
  EXPECT_NEAR((calcVaneNormal_K(0, h) - Eigen::Vector3d(1, 0, 0)).norm(), 0.0, 1e-16);
  EXPECT_NEAR((calcVaneNormal_K(0.3, h) - Eigen::Vector3d(1, 0, 0)).norm(), 0.0, 1e-16);
  const double r = std::sqrt(0.5);  // 45 degrees each: (r, -r r, r r), 1 ulp each
  EXPECT_NEAR((calcVaneNormal_K(kPi / 4, kPi / 4) - Eigen::Vector3d(r, -0.5, 0.5)).norm(), 0.0,
              4e-16);
}

TEST(VaneNormal, EqualsR1TimesR2TimesE3) {
  for (double a1 : {-1.5, -0.4, 0.0, 0.9, kPi / 2})
    for (double a2 : {-kPi / 2, -0.7, 0.0, 0.3, 1.2}) {
      const Eigen::Vector3d expected =
          Eigen::AngleAxisd(a1, Eigen::Vector3d::UnitX()) *
          (Eigen::AngleAxisd(a2, Eigen::Vector3d::UnitY()) * Eigen::Vector3d::UnitZ());
      EXPECT_NEAR((calcVaneNormal_K(a1, a2) - expected).norm(), 0.0, 1e-15);
    }
}

TEST(VaneNormal, AnglesInvertTheNormal) {
  for (int i = 0; i <= 20; ++i)
    for (int j = 1; j < 20; ++j) {  // |alpha2| < pi/2: alpha1 is undefined at the poles
      const double a1 = -kPi / 2 + kPi * i / 20, a2 = -kPi / 2 + kPi * j / 20;
      const Eigen::Vector2d a = calcVaneAngles_K(calcVaneNormal_K(a1, a2));
      EXPECT_NEAR(a[0], a1, 1e-14) << a1 << " " << a2;
      EXPECT_NEAR(a[1], a2, 1e-14) << a1 << " " << a2;
    }
  // Round-off beyond |n_x| = 1 is clamped, not NaN.
  const Eigen::Vector2d pole = calcVaneAngles_K(Eigen::Vector3d(1 + 2.5e-16, 0, 0));
  EXPECT_EQ(pole[1], kPi / 2);
}

TEST(LateralColumns, AreF2F3OfEachVane) {
  for (int i = 0; i < kNumVanes; ++i) {
    EXPECT_EQ(kLateralColumns[2 * i], 3 * i + 1);
    EXPECT_EQ(kLateralColumns[2 * i + 1], 3 * i + 2);
  }
  Matrix3x12 M;
  for (int c = 0; c < kNumVaneForces; ++c) M.col(c).setConstant(c);
  const Matrix3x8 l = selectLateralColumns(M);
  for (int j = 0; j < kNumLateral; ++j) EXPECT_EQ(l(1, j), kLateralColumns[j]);
  const Matrix3x8 first = selectLateralColumns(M, {{0, 3, 6, 9, 1, 4, 7, 10}});
  EXPECT_EQ(first(2, 1), 3);
}

// Point vanes at L d_i with forces along K y and K z: the lateral torques per unit force are
// L d_i x K_i y = L B z and L d_i x K_i z, so B_Theta_l B_Theta_l^T = L^2 diag(2, 2, 4) and
// R = (1/L) [0 0 0 1/2 0 0 0 -1/2; 0 -1/2 0 0 0 1/2 0 0; 1/4 0 1/4 0 1/4 0 1/4 0].
TEST(CalcR, ClosedFormForPointVanes) {
  const double L = 75.0;
  Matrix3x12 B_Theta;
  for (int i = 1; i <= kNumVanes; ++i) {
    const Eigen::Matrix3d R_BK = calcR_BK(i);
    for (int c = 0; c < 3; ++c)
      B_Theta.col(3 * (i - 1) + c) = (L * calcBoomDirection_B(i)).cross(R_BK.col(c));
  }
  const Matrix3x8 R = calcR(selectLateralColumns(B_Theta));
  Matrix3x8 expected;
  expected << 0, 0, 0, 0.5, 0, 0, 0, -0.5,  //
      0, -0.5, 0, 0, 0, 0.5, 0, 0,          //
      0.25, 0, 0.25, 0, 0.25, 0, 0.25, 0;
  expected /= L;
  EXPECT_NEAR((R - expected).cwiseAbs().maxCoeff(), 0.0, 1e-17);
  EXPECT_NEAR((R * selectLateralColumns(B_Theta).transpose() - Eigen::Matrix3d::Identity())
                  .cwiseAbs()
                  .maxCoeff(),
              0.0, 1e-15);
}

TEST(CalcR, SingularityCheck) {
  const double L = 75.0;
  Matrix3x8 B;
  B << 0, 0, 0, L, 0, 0, 0, -L,  //
      0, -L, 0, 0, 0, L, 0, 0,   //
      L, 0, L, 0, L, 0, L, 0;
  EXPECT_NO_THROW(calcR(B));
  // No torque about x3: G singular.
  Matrix3x8 noZ = B;
  noZ.row(2).setZero();
  EXPECT_THAT([&] { calcR(noZ); }, testing::ThrowsMessage<InputError>(HasSubstr("singular")));
  // Nearly singular: a row 1e-7 of the others gives a pivot ratio ~1e-14 < 1e-12; 1e-5
  // gives ~1e-10 and is accepted (and then exact: R B^T = 1).
  Matrix3x8 weak = B;
  weak.row(0) *= 1e-7;
  EXPECT_THROW(calcR(weak), InputError);
  weak = B;
  weak.row(0) *= 1e-5;
  const Matrix3x8 R = calcR(weak);
  EXPECT_NEAR((R * weak.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 0.0,
              1e-9);
  // All zero and non-finite inputs.
  EXPECT_THROW(calcR(Matrix3x8::Zero()), InputError);
  Matrix3x8 nan = B;
  nan(1, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(calcR(nan), InputError);
  // An InputError is a std::invalid_argument (the callers' catch sites).
  EXPECT_THROW(calcR(noZ), std::invalid_argument);
}

}  // namespace
}  // namespace sail
