// Tests of colormap.h: band edges, clamping, degenerate range, monotone luminance.
#include <gtest/gtest.h>

#include "sail/simbody_sail/colormap.h"

namespace sail {
namespace {

TEST(Colormap, BandsAreEqualWidthAndClamped) {
  EXPECT_EQ(calcDisplacementBand(-1.0, -1.0, 1.0), 0);
  EXPECT_EQ(calcDisplacementBand(1.0, -1.0, 1.0), kDisplacementColorBands - 1);
  EXPECT_EQ(calcDisplacementBand(-5.0, -1.0, 1.0), 0);
  EXPECT_EQ(calcDisplacementBand(5.0, -1.0, 1.0), kDisplacementColorBands - 1);
  for (int b = 0; b < kDisplacementColorBands; ++b) {
    const Eigen::Vector2d r = calcBandRange(b, -1.0, 2.0);
    EXPECT_NEAR(r[1] - r[0], 3.0 / kDisplacementColorBands, 1e-15);
    EXPECT_EQ(calcDisplacementBand(0.5 * (r[0] + r[1]), -1.0, 2.0), b);
  }
  EXPECT_EQ(calcDisplacementBand(0.3, 0.0, 0.0), kDisplacementColorBands / 2);
}

TEST(Colormap, ViridisLuminanceIncreases) {
  double prev = -1;
  for (int b = 0; b < kDisplacementColorBands; ++b) {
    const Eigen::Vector3d c = calcBandColor(b);
    EXPECT_TRUE((c.array() >= 0).all() && (c.array() <= 1).all());
    const double lum = 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    EXPECT_GT(lum, prev) << "band " << b;
    prev = lum;
  }
  EXPECT_EQ(calcDisplacementColor(0.99, 0.0, 1.0), calcBandColor(kDisplacementColorBands - 1));
}

}  // namespace
}  // namespace sail
