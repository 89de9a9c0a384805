#pragma once
/// \file image.h
/// An 8-bit RGBA image (row 0 at the top) and its PNG reader and writer (libpng).

#include <cstdint>
#include <string>
#include <vector>

namespace sail {

/// 8-bit RGBA pixels, row-major, row 0 at the top, 4 bytes per pixel.
struct Image {
  int width = 0;                   ///< [px]
  int height = 0;                  ///< [px]
  std::vector<std::uint8_t> rgba;  ///< width * height * 4 bytes

  Image() = default;
  /// A \p width x \p height image filled with one colour.
  Image(int width, int height, std::uint8_t r = 0, std::uint8_t g = 0, std::uint8_t b = 0,
        std::uint8_t a = 255);
  std::uint8_t* pixel(int x, int y) { return &rgba[(static_cast<std::size_t>(y) * width + x) * 4]; }
  const std::uint8_t* pixel(int x, int y) const {
    return &rgba[(static_cast<std::size_t>(y) * width + x) * 4];
  }
};

/// Writes \p image as an 8-bit RGBA PNG. \p compressionLevel 0..9 (zlib); the default 1 with
/// PNG filtering off is about 8 ms for 1280x720 (level 6 costs 45-70 ms). Writes to a
/// temporary file beside \p path and renames it, so a reader never sees a partial frame.
/// Throws sail::InputError for an empty image or a bad level, sail::IoError
/// naming the file for I/O failures.
void writePng(const Image& image, const std::string& path, int compressionLevel = 1);

/// Reads any PNG (palette, grey, 16-bit are converted) as 8-bit RGBA. Throws
/// sail::IoError naming the file if it is missing or not a valid PNG.
Image readPng(const std::string& path);

}  // namespace sail
