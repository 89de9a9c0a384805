#include "sail/simbody_sail/colormap.h"

#include <algorithm>
#include <cmath>

namespace sail {

namespace {
// viridis at (k + 0.5) / 12, k = 0..11 (matplotlib 3.6, rounded to 4 digits).
constexpr double kViridis12[kDisplacementColorBands][3] = {
    {0.2788, 0.0621, 0.3866}, {0.2788, 0.1755, 0.4834}, {0.2504, 0.2743, 0.5331},
    {0.2105, 0.3637, 0.5522}, {0.1727, 0.4488, 0.5579}, {0.1419, 0.5265, 0.5560},
    {0.1197, 0.6038, 0.5414}, {0.1579, 0.6838, 0.5017}, {0.2815, 0.7552, 0.4326},
    {0.4587, 0.8164, 0.3297}, {0.6785, 0.8637, 0.1895}, {0.8963, 0.8936, 0.0963}};
}  // namespace

int calcDisplacementBand(double value, double vmin, double vmax) {
  if (!(vmax > vmin) || !std::isfinite(value)) return kDisplacementColorBands / 2;
  const double x = (value - vmin) / (vmax - vmin);
  const int band = static_cast<int>(std::floor(x * kDisplacementColorBands));
  return std::clamp(band, 0, kDisplacementColorBands - 1);
}

Eigen::Vector3d calcBandColor(int band) {
  const int k = std::clamp(band, 0, kDisplacementColorBands - 1);
  return {kViridis12[k][0], kViridis12[k][1], kViridis12[k][2]};
}

Eigen::Vector3d calcDisplacementColor(double value, double vmin, double vmax) {
  return calcBandColor(calcDisplacementBand(value, vmin, vmax));
}

Eigen::Vector2d calcBandRange(int band, double vmin, double vmax) {
  const int k = std::clamp(band, 0, kDisplacementColorBands - 1);
  const double w = (vmax - vmin) / kDisplacementColorBands;
  return {vmin + k * w, vmin + (k + 1) * w};
}

}  // namespace sail
