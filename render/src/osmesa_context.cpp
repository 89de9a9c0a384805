// The OSMesa implementation of Renderer::Context. Link OSMesa only: libOSMesa exports the gl*
// entry points itself, and linking libGL as well silently gives black frames.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "gl_context.h"
#include "sail/common/errors.h"

namespace sail {
namespace {

class OsMesaContext final : public Renderer::Context {
 public:
  OsMesaContext() {
    ctx_ = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
    if (!ctx_) throw IoError("Renderer: OSMesaCreateContextExt(RGBA, depth 24) failed");
  }
  ~OsMesaContext() override { OSMesaDestroyContext(ctx_); }

  const std::uint8_t* makeCurrent(int width, int height) override {
    const std::size_t bytes = static_cast<std::size_t>(width) * height * 4;
    if (buffer_.size() != bytes) buffer_.assign(bytes, 0);
    if (!OSMesaMakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, width, height))
      throw IoError("Renderer: OSMesaMakeCurrent failed for " + std::to_string(width) + " x " +
                    std::to_string(height) + " px");
    GLint depthBits = 0;
    glGetIntegerv(GL_DEPTH_BITS, &depthBits);
    if (depthBits < 24)
      throw IoError("Renderer: OSMesa context has " + std::to_string(depthBits) +
                    " depth bits, need 24");
    return buffer_.data();
  }

 private:
  OSMesaContext ctx_ = nullptr;
  std::vector<std::uint8_t> buffer_;
};

}  // namespace

std::unique_ptr<Renderer::Context> makeOffscreenContext() {
  return std::make_unique<OsMesaContext>();
}

}  // namespace sail
