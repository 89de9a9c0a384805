#include "sail/overlay.h"

#include "sail/colormap.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>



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
    throw std::invalid_argument("drawText: scale = " + std::to_string(scale) + " px must be >= 1");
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

void drawOverlay(Image& image, const Overlay& overlay) {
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
    if (!(lg.vmax > lg.vmin) || !std::isfinite(lg.vmin) || !std::isfinite(lg.vmax))
      throw std::invalid_argument("Legend: vmin = " + formatValue(lg.vmin) +
                                  ", vmax = " + formatValue(lg.vmax) + ": need finite vmin < vmax");
    const Colormap map = lg.colormap ? lg.colormap : Colormap(calcLegendColor);
    const int barW = 8 * s, barH = std::max(20, image.height * 45 / 100);
    const std::string top = formatValue(lg.vmax), bottom = formatValue(lg.vmin);
    const int labelW = std::max(measureText(top, s)[0], measureText(bottom, s)[0]);
    const int titleW = measureText(lg.label, s)[0];
    const int panelW = std::max(barW + 3 * s + labelW, titleW) + 2 * margin;
    const int panelX = image.width - panelW - margin;
    const int barX = panelX + margin, barY = margin + lineH + margin;
    fillRect(image, panelX, margin, panelW, barH + 2 * lineH + 2 * margin, {0.0, 0.0, 0.0}, 0.45);
    drawText(image, panelX + margin, margin + margin / 2, lg.label, s, {1.0, 1.0, 1.0});
    for (int y = 0; y < barH; ++y) {
      const double v = lg.vmax - (lg.vmax - lg.vmin) * (y + 0.5) / barH;
      fillRect(image, barX, barY + y, barW, 1, map(v, lg.vmin, lg.vmax), 1.0);
    }
    const int textX = barX + barW + 3 * s;
    drawText(image, textX, barY - 1, top, s, {1.0, 1.0, 1.0});
    drawText(image, textX, barY + barH - kGlyphH * s - 1, bottom, s, {1.0, 1.0, 1.0});
    if (lg.vmin < 0 && lg.vmax > 0) {  // the zero tick of a signed quantity, across the bar
      const int y0 = barY + static_cast<int>(std::lround(barH * lg.vmax / (lg.vmax - lg.vmin)));
      fillRect(image, barX, y0, barW + 2 * s, std::max(1, s / 2), {0.0, 0.0, 0.0}, 0.8);
      const int zy = y0 - kGlyphH * s / 2;
      if (zy > barY + lineH && zy < barY + barH - 2 * lineH)
        drawText(image, textX + 2 * s, zy, "0", s, {1.0, 1.0, 1.0});
    }
  }
}

}  // namespace sail
