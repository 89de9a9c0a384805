#include "sail/render/overlay.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "sail/common/errors.h"
#include "sail/simbody_sail/colormap.h"

namespace sail {
namespace {

// 5x7 glyphs for ASCII 32..126, one byte per row (top first), bit 4 = leftmost column.
// Drawn for this project.
constexpr unsigned char kFont[95][7] = {
#include "font5x7.inc"
};
constexpr int kGlyphW = 5, kGlyphH = 7, kAdvance = 6, kLineGap = 3;

/// Blends \p rgb with opacity \p a into pixel (x, y) if inside the image.
void blend(Image& im, int x, int y, const Rgb& rgb, double a) {
  if (x < 0 || y < 0 || x >= im.width || y >= im.height) return;
  std::uint8_t* p = im.pixel(x, y);
  for (int k = 0; k < 3; ++k)
    p[k] = static_cast<std::uint8_t>(std::lround((1 - a) * p[k] + a * 255.0 * rgb[k]));
}

void fillRect(Image& im, int x0, int y0, int w, int h, const Rgb& rgb, double a) {
  for (int y = std::max(0, y0); y < std::min(im.height, y0 + h); ++y)
    for (int x = std::max(0, x0); x < std::min(im.width, x0 + w); ++x) blend(im, x, y, rgb, a);
}

bool glyphBit(char c, int col, int row) {
  const unsigned char u = static_cast<unsigned char>(c);
  const int index = (u >= 32 && u <= 126) ? u - 32 : '?' - 32;
  return (kFont[index][row] >> (kGlyphW - 1 - col)) & 1;
}

std::string formatValue(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

int autoScale(const Image& im, int requested) {
  return requested > 0 ? requested : std::max(1, im.height / 300);
}

}  // namespace

Rgb calcSmoothColor(double value, double vmin, double vmax) {
  // matplotlib 3.6 viridis at i / 16, i = 0..16, rounded to 4 digits.
  static constexpr double kViridis17[17][3] = {
      {0.2670, 0.0049, 0.3294}, {0.2823, 0.0950, 0.4173}, {0.2788, 0.1755, 0.4834},
      {0.2590, 0.2515, 0.5247}, {0.2297, 0.3224, 0.5457}, {0.1994, 0.3876, 0.5546},
      {0.1727, 0.4488, 0.5579}, {0.1490, 0.5081, 0.5573}, {0.1276, 0.5669, 0.5506},
      {0.1206, 0.6258, 0.5335}, {0.1579, 0.6838, 0.5017}, {0.2461, 0.7389, 0.4520},
      {0.3692, 0.7889, 0.3829}, {0.5160, 0.8312, 0.2943}, {0.6785, 0.8637, 0.1895},
      {0.8456, 0.8873, 0.0997}, {0.9932, 0.9062, 0.1439}};
  double x = vmax > vmin && std::isfinite(value) ? (value - vmin) / (vmax - vmin) : 0.5;
  x = std::clamp(x, 0.0, 1.0) * 16.0;
  const int i = std::min(15, static_cast<int>(std::floor(x)));
  const double f = x - i;
  return {kViridis17[i][0] + f * (kViridis17[i + 1][0] - kViridis17[i][0]),
          kViridis17[i][1] + f * (kViridis17[i + 1][1] - kViridis17[i][1]),
          kViridis17[i][2] + f * (kViridis17[i + 1][2] - kViridis17[i][2])};
}

Rgb calcLegendColor(double value, double vmin, double vmax) {
  const Eigen::Vector3d c = calcDisplacementColor(value, vmin, vmax);
  return {c[0], c[1], c[2]};
}

std::array<int, 2> measureText(const std::string& text, int scale) {
  const int n = static_cast<int>(text.size());
  return {n == 0 ? 0 : (n * kAdvance - 1) * scale + 2, kGlyphH * scale + 2};
}

void drawText(Image& image, int x, int y, const std::string& text, int scale, const Rgb& color) {
  if (scale < 1)
    throw sail::InputError("drawText: scale = " + std::to_string(scale) + " px must be >= 1");
  // Outline pass then glyph pass; the outline is the glyph dilated by one pixel.
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t i = 0; i < text.size(); ++i) {
      const int gx = x + 1 + static_cast<int>(i) * kAdvance * scale;
      for (int row = 0; row < kGlyphH; ++row)
        for (int col = 0; col < kGlyphW; ++col) {
          if (!glyphBit(text[i], col, row)) continue;
          const int px = gx + col * scale, py = y + 1 + row * scale;
          if (pass == 0)
            fillRect(image, px - 1, py - 1, scale + 2, scale + 2, {0.0, 0.0, 0.0}, 0.55);
          else
            fillRect(image, px, py, scale, scale, color, 1.0);
        }
    }
  }
}

namespace {

/// Geometry of the legend panel and its labels, shared by drawing and calcLegendLabelBoxes.
struct LegendLayout {
  int panelX, panelY, panelW, panelH;
  int barX, barY, barW, barH;
  int titleX, titleY;
  std::string top, bottom;
  int textX, topY, bottomY;
  bool zeroTick = false, zeroLabel = false;
  int zeroY = 0, zeroLabelX = 0, zeroLabelY = 0;
};

bool overlaps(const std::array<int, 4>& a, const std::array<int, 4>& b, int gap) {
  return a[0] < b[0] + b[2] + gap && b[0] < a[0] + a[2] + gap && a[1] < b[1] + b[3] + gap &&
         b[1] < a[1] + a[3] + gap;
}

LegendLayout layoutLegend(const Legend& lg, int width, int height, int s) {
  if (!(lg.vmax > lg.vmin) || !std::isfinite(lg.vmin) || !std::isfinite(lg.vmax))
    throw sail::InputError("Legend: vmin = " + formatValue(lg.vmin) +
                           ", vmax = " + formatValue(lg.vmax) + ": need finite vmin < vmax");
  const int lineH = (kGlyphH + kLineGap) * s;
  const int margin = 6 * s;
  LegendLayout L;
  L.barW = 8 * s;
  L.barH = std::max(20, height * 45 / 100);
  L.top = formatValue(lg.vmax);
  L.bottom = formatValue(lg.vmin);
  const int labelW = std::max(
      {measureText(L.top, s)[0], measureText(L.bottom, s)[0], measureText("0", s)[0] + 2 * s});
  const int titleW = measureText(lg.label, s)[0];
  L.panelW = std::max(L.barW + 3 * s + labelW, titleW) + 2 * margin;
  L.panelX = width - L.panelW - margin;
  L.panelY = margin;
  L.panelH = L.barH + 2 * lineH + 2 * margin;
  L.barX = L.panelX + margin;
  L.barY = margin + lineH + margin;
  L.titleX = L.panelX + margin;
  L.titleY = margin + margin / 2;
  L.textX = L.barX + L.barW + 3 * s;
  L.topY = L.barY - 1;
  L.bottomY = L.barY + L.barH - kGlyphH * s - 1;
  if (lg.vmin < 0 && lg.vmax > 0) {  // the zero tick of a signed quantity, across the bar
    L.zeroTick = true;
    L.zeroY = L.barY + static_cast<int>(std::lround(L.barH * lg.vmax / (lg.vmax - lg.vmin)));
    L.zeroLabelX = L.textX + 2 * s;
    L.zeroLabelY = L.zeroY - (kGlyphH * s) / 2 - 1;
    // The "0" label only where it clears the end labels by a glyph pixel (the tick is drawn
    // anyway): a range like [-0.2, 0.0276] has its zero right under the top label.
    const auto zs = measureText("0", s);
    const std::array<int, 4> zero{L.zeroLabelX, L.zeroLabelY, zs[0], zs[1]};
    const auto ts = measureText(L.top, s), bs = measureText(L.bottom, s);
    L.zeroLabel = !overlaps(zero, {L.textX, L.topY, ts[0], ts[1]}, s) &&
                  !overlaps(zero, {L.textX, L.bottomY, bs[0], bs[1]}, s);
  }
  return L;
}

/// The axes gizmo: a disc of radius r at the bottom left, each axis a line from its centre.
void drawTriad(Image& image, const Overlay& overlay, const double* R, int s) {
  const int margin = 6 * s;
  const int r = std::max(12, image.height / 11);
  const int cx = margin + r + 6 * s, cy = image.height - margin - r - 8 * s - kGlyphH * s;
  fillRect(image, cx - r - 5 * s, cy - r - 5 * s, 2 * r + 10 * s, 2 * r + 12 * s + kGlyphH * s,
           {0.0, 0.0, 0.0}, 0.45);
  struct Item {
    double x, y, z;
    const TriadAxis* axis;
  };
  std::vector<Item> items;
  for (const TriadAxis& a : overlay.triad) {
    const double n =
        std::sqrt(a.dir_I[0] * a.dir_I[0] + a.dir_I[1] * a.dir_I[1] + a.dir_I[2] * a.dir_I[2]);
    if (!(n > 0) || !std::isfinite(n))
      throw sail::InputError("Overlay triad axis '" + a.label +
                             "': direction must be finite and non-zero");
    // Unit directions are drawn at full length; shorter ones (e.g. the Sun at 0.6, so that it
    // and an axis along it are both seen) in proportion, longer ones clamped to full length.
    const double len = std::min(1.0, n);
    double d[3] = {len * a.dir_I[0] / n, len * a.dir_I[1] / n, len * a.dir_I[2] / n}, c[3];
    for (int i = 0; i < 3; ++i)
      c[i] = R ? R[3 * i] * d[0] + R[3 * i + 1] * d[1] + R[3 * i + 2] * d[2] : d[i];
    items.push_back({c[0], c[1], c[2], &a});
  }
  // Far axes first (pointing away from the viewer), drawn dimmer.
  std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.z < b.z; });
  const int width = std::max(1, s);
  for (const Item& it : items) {
    const double dim = it.z < 0 ? 0.55 : 1.0;
    const Rgb col{it.axis->color[0] * dim, it.axis->color[1] * dim, it.axis->color[2] * dim};
    const double ex = cx + 0.8 * r * it.x, ey = cy - 0.8 * r * it.y;
    const int steps = std::max(2, static_cast<int>(std::ceil(0.8 * r)) * 2);
    for (int k = 0; k <= steps; ++k) {
      const double t = static_cast<double>(k) / steps;
      const int px = static_cast<int>(std::lround(cx + t * (ex - cx))) - width / 2;
      const int py = static_cast<int>(std::lround(cy + t * (ey - cy))) - width / 2;
      fillRect(image, px, py, width + 1, width + 1, col, 1.0);
    }
    const auto ts = measureText(it.axis->label, s);
    const double lx = cx + (0.8 * r + 4 * s) * it.x, ly = cy - (0.8 * r + 4 * s) * it.y;
    drawText(image, static_cast<int>(std::lround(lx - ts[0] / 2.0)),
             static_cast<int>(std::lround(ly - ts[1] / 2.0)), it.axis->label, s, col);
  }
  if (!overlay.triadTitle.empty()) {
    const auto ts = measureText(overlay.triadTitle, s);
    drawText(image, cx - ts[0] / 2, cy + r + 3 * s, overlay.triadTitle, s, {0.85, 0.85, 0.85});
  }
}

}  // namespace

std::vector<std::array<int, 4>> calcLegendLabelBoxes(const Legend& legend, int width, int height,
                                                     int scale) {
  const LegendLayout L = layoutLegend(legend, width, height, scale);
  const auto ts = measureText(L.top, scale), bs = measureText(L.bottom, scale);
  std::vector<std::array<int, 4>> boxes = {{L.textX, L.topY, ts[0], ts[1]},
                                           {L.textX, L.bottomY, bs[0], bs[1]}};
  if (L.zeroLabel) {
    const auto zs = measureText("0", scale);
    boxes.push_back({L.zeroLabelX, L.zeroLabelY, zs[0], zs[1]});
  }
  return boxes;
}

void drawOverlay(Image& image, const Overlay& overlay, const double* R_CI) {
  const int s = autoScale(image, overlay.textScale);
  const int lineH = (kGlyphH + kLineGap) * s;
  const int margin = 6 * s;
  if (!overlay.caption.empty()) {
    int w = 0;
    for (const std::string& line : overlay.caption) w = std::max(w, measureText(line, s)[0]);
    const int h = static_cast<int>(overlay.caption.size()) * lineH + kLineGap * s;
    fillRect(image, margin, margin, w + 2 * margin, h + margin, {0.0, 0.0, 0.0}, 0.45);
    int y = margin + margin / 2 + kLineGap * s / 2;
    for (const std::string& line : overlay.caption) {
      drawText(image, 2 * margin, y, line, s, {1.0, 1.0, 1.0});
      y += lineH;
    }
  }
  if (overlay.legend) {
    const Legend& lg = *overlay.legend;
    const LegendLayout L = layoutLegend(lg, image.width, image.height, s);
    const Colormap map = lg.colormap ? lg.colormap : Colormap(calcLegendColor);
    fillRect(image, L.panelX, L.panelY, L.panelW, L.panelH, {0.0, 0.0, 0.0}, 0.45);
    drawText(image, L.titleX, L.titleY, lg.label, s, {1.0, 1.0, 1.0});
    for (int y = 0; y < L.barH; ++y) {
      const double v = lg.vmax - (lg.vmax - lg.vmin) * (y + 0.5) / L.barH;
      fillRect(image, L.barX, L.barY + y, L.barW, 1, map(v, lg.vmin, lg.vmax), 1.0);
    }
    drawText(image, L.textX, L.topY, L.top, s, {1.0, 1.0, 1.0});
    drawText(image, L.textX, L.bottomY, L.bottom, s, {1.0, 1.0, 1.0});
    if (L.zeroTick) {
      fillRect(image, L.barX, L.zeroY, L.barW + 2 * s, std::max(1, s / 2), {0.0, 0.0, 0.0}, 0.8);
      if (L.zeroLabel) drawText(image, L.zeroLabelX, L.zeroLabelY, "0", s, {1.0, 1.0, 1.0});
    }
  }
  if (!overlay.triad.empty()) drawTriad(image, overlay, R_CI, s);
}

}  // namespace sail
