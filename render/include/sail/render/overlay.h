#pragma once
/// \file overlay.h
/// 2-D items drawn over a rendered frame: caption lines and a colour legend bar, with a small
/// built-in 5x7 bitmap font (printable ASCII). Pure CPU raster work on an Image, so it is the
/// same whatever GL context made the frame.

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "sail/render/image.h"

namespace sail {

/// RGB colour, components in [0, 1].
using Rgb = std::array<double, 3>;

/// Maps a value in [vmin, vmax] to a colour (the same function must colour the geometry).
using Colormap = std::function<Rgb(double value, double vmin, double vmax)>;

/// The legend colormap used when none is given: sail::calcDisplacementColor of
/// simbody_sail/include/sail/simbody_sail/colormap.h (12 viridis bands), the map the sail's
/// decorations use, so legend and membrane colours agree.
Rgb calcLegendColor(double value, double vmin, double vmax);
/// Continuous viridis (matplotlib, 17 samples linearly interpolated) of \p value over
/// [vmin, vmax], clamped: the smooth per-vertex colours of the sail's membranes.
Rgb calcSmoothColor(double value, double vmin, double vmax);

/// A direction drawn in the axes gizmo (bottom-left corner): e.g. the inertial x, y, z axes
/// and the Sun direction.
struct TriadAxis {
  std::array<double, 3> dir_I;  ///< direction in Ground; length 1 = full gizmo radius (< 1 shorter)
  Rgb color;
  std::string label;  ///< drawn at the tip
};

/// A vertical colour bar at the right edge of the frame.
struct Legend {
  double vmin = -1;   ///< value at the bottom of the bar (< vmax)
  double vmax = 1;    ///< value at the top of the bar
  std::string label;  ///< title above the bar, e.g. "w [m]"
  Colormap colormap;  ///< empty: calcLegendColor
};

/// Everything drawn in screen space.
struct Overlay {
  std::vector<std::string> caption;  ///< lines, top-left, on a translucent panel
  std::optional<Legend> legend;      ///< colour bar, right edge
  /// Axes gizmo, bottom left: each direction as the camera sees it (orthographic), so the
  /// Ground axes turn on screen as the camera does. Empty: no gizmo.
  std::vector<TriadAxis> triad;
  std::string triadTitle = "inertial";  ///< text under the gizmo
  /// Glyph pixel size [px]; 0 = automatic (image height / 300, at least 1).
  int textScale = 0;
};

/// Draws \p text with its top-left corner at (x, y) [px], glyph pixels \p scale px square,
/// with a one-pixel dark outline so it reads on any background. Characters outside
/// printable ASCII are drawn as '?'. Clipped at the image border.
void drawText(Image& image, int x, int y, const std::string& text, int scale, const Rgb& color);
/// Width and height [px] drawText uses for \p text.
std::array<int, 2> measureText(const std::string& text, int scale);
/// Draws caption, legend and triad of \p overlay onto \p image. \p R_CI (row-major 3x3,
/// Ground to camera: x right, y up, z towards the viewer) orients the triad; nullptr = identity.
void drawOverlay(Image& image, const Overlay& overlay, const double* R_CI = nullptr);

/// Screen boxes [x, y, width, height] (px) of the legend's value labels (top, bottom and, if
/// drawn, zero) for \p legend on an image of \p width x \p height px at text scale \p scale:
/// what drawOverlay draws, for tests that the labels never overlap.
std::vector<std::array<int, 4>> calcLegendLabelBoxes(const Legend& legend, int width, int height,
                                                     int scale);

}  // namespace sail
