#pragma once
// Internal: the off-screen GL context behind a Renderer. One implementation today
// (osmesa_context.cpp); an EGL + llvmpipe one can replace it without touching gl_draw.cpp.

#include <cstdint>
#include <memory>

#include "sail/render/renderer.h"

namespace sail {

class Renderer::Context {
 public:
  virtual ~Context() = default;
  /// Makes the context current with an RGBA colour buffer of \p width x \p height pixels and
  /// a depth buffer of at least 24 bits; returns the colour buffer (row 0 at the bottom).
  virtual const std::uint8_t* makeCurrent(int width, int height) = 0;
};

/// Creates the default off-screen context. Throws sail::IoError if GL is unavailable.
std::unique_ptr<Renderer::Context> makeOffscreenContext();

}  // namespace sail
