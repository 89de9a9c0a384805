#pragma once
/// \file colormap.h
/// The banded colour map used for the sail's out-of-plane displacement, shared by the plugin's
/// decorations (FlexibleSail, calcDecorativeGeometryAndAppend) and the renderer's legend so that
/// both show the same colours for the same values. No Simbody dependency.

#include <Eigen/Core>

namespace sail {

/// Number of colour bands of the displacement map [-].
inline constexpr int kDisplacementColorBands = 12;

/// Band index 0..kDisplacementColorBands-1 of \p value [m] in the range [\p vmin, \p vmax] [m]:
/// equal-width bands, values outside the range clamped to the end bands. A degenerate range
/// (vmax <= vmin, e.g. an undeformed sail) puts every value in the middle band.
int calcDisplacementBand(double value, double vmin, double vmax);

/// RGB colour in [0, 1]^3 of band \p band (clamped to the valid range): matplotlib's
/// perceptually uniform "viridis" map sampled at the band centres (band + 1/2)/bands.
Eigen::Vector3d calcBandColor(int band);

/// Colour of \p value [m] in [\p vmin, \p vmax] [m]: calcBandColor(calcDisplacementBand(...)).
Eigen::Vector3d calcDisplacementColor(double value, double vmin, double vmax);

/// Lower and upper edge [m] of band \p band of the range [\p vmin, \p vmax], for a legend.
Eigen::Vector2d calcBandRange(int band, double vmin, double vmax);

}  // namespace sail
