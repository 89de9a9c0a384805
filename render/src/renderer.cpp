#include "sail/render/renderer.h"

#include <algorithm>
#include <stdexcept>

#include "gl_context.h"
#include "sail/common/errors.h"
#include "scene.h"

namespace sail {
namespace {

/// Box-filters the k x supersampled bottom-up buffer into a top-down image.
Image downsample(const std::uint8_t* src, int w, int h, int k) {
  Image out(w, h);
  const int sw = w * k, sh = h * k;
  const int n = k * k;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      int sum[4] = {0, 0, 0, 0};
      for (int j = 0; j < k; ++j) {
        const int sy = sh - 1 - (y * k + j);  // flip: GL row 0 is the bottom row
        const std::uint8_t* row = src + (static_cast<std::size_t>(sy) * sw + x * k) * 4;
        for (int i = 0; i < k; ++i)
          for (int c = 0; c < 4; ++c) sum[c] += row[4 * i + c];
      }
      std::uint8_t* p = out.pixel(x, y);
      for (int c = 0; c < 3; ++c) p[c] = static_cast<std::uint8_t>((sum[c] + n / 2) / n);
      p[3] = 255;
    }
  return out;
}

}  // namespace

Renderer::Renderer(const RenderOptions& options) : options_(options) {
  if (options.supersample < 1 || options.supersample > 4)
    throw sail::InputError("RenderOptions: supersample = " + std::to_string(options.supersample) +
                           " outside [1, 4]");
  if (!(options.ambient >= 0 && options.ambient <= 1))
    throw sail::InputError("RenderOptions: ambient = " + sail::formatNumber(options.ambient) +
                           " outside [0, 1]");
  if (!(options.defaultLineWidth > 0) || !(options.defaultPointSize > 0))
    throw sail::InputError(
        "RenderOptions: defaultLineWidth and defaultPointSize [px] must "
        "be > 0");
  context_ = makeOffscreenContext();
}

Renderer::~Renderer() = default;

Image Renderer::render(const SimTK::MultibodySystem& system, const SimTK::State& state,
                       const Camera& camera, const Overlay& overlay,
                       const std::vector<ColoredMesh>& extra) {
  if (state.getSystemStage() < SimTK::Stage::Position)
    throw sail::InputError("Renderer::render: state realized to stage " +
                           state.getSystemStage().getName() + "; realize it to Position or later");
  SimTK::Array_<SimTK::DecorativeGeometry> geometry;
  for (SimTK::Stage stage = SimTK::Stage::Topology; stage <= state.getSystemStage(); ++stage)
    system.calcDecorativeGeometryAndAppend(state, stage, geometry);
  return renderGeometry(geometry, system.getMatterSubsystem(), state, camera, overlay, extra);
}

Image Renderer::renderGeometry(const SimTK::Array_<SimTK::DecorativeGeometry>& geometry,
                               const SimTK::SimbodyMatterSubsystem& matter,
                               const SimTK::State& state, const Camera& camera,
                               const Overlay& overlay, const std::vector<ColoredMesh>& extra) {
  const bool needsPositions =
      camera.getMode() != Camera::Mode::FixedInGround ||
      std::any_of(geometry.begin(), geometry.end(),
                  [](const SimTK::DecorativeGeometry& g) { return g.getBodyId() != 0; });
  if (needsPositions && state.getSystemStage() < SimTK::Stage::Position)
    throw sail::InputError("Renderer: state realized to stage " + state.getSystemStage().getName() +
                           "; body-fixed geometry or cameras need Position");
  detail::Scene scene;
  detail::SceneBuilder builder(matter, state, options_, scene);
  for (const SimTK::DecorativeGeometry& g : geometry)
    if (!options_.skipGeometry || !options_.skipGeometry(g)) g.implementGeometry(builder);
  for (const ColoredMesh& m : extra) builder.addColoredMesh(m);

  const CameraPose pose = camera.calcPose(matter, state);
  const int w = camera.getWidth(), h = camera.getHeight();
  // Keep the supersampled buffer within 8192 px a side (memory and llvmpipe limits).
  const int k = std::max(1, std::min(options_.supersample, 8192 / std::max(w, h)));
  const std::uint8_t* buffer = context_->makeCurrent(w * k, h * k);
  detail::drawScene(scene, camera, pose, w * k, h * k, static_cast<float>(k), options_);
  Image image = downsample(buffer, w, h, k);

  // Screen-space items after the 3-D pass: scene-text labels, then caption and legend.
  const int s = overlay.textScale > 0 ? overlay.textScale : std::max(1, h / 300);
  for (const detail::Label& label : scene.labels) {
    const SimTK::Vec3 px = camera.projectToPixel(pose, label.p_I);
    if (px[2] > 0)
      drawText(image, static_cast<int>(px[0]), static_cast<int>(px[1]), label.text, s, label.color);
  }
  Overlay all = overlay;
  if (options_.drawScreenText)
    all.caption.insert(all.caption.end(), scene.screenText.begin(), scene.screenText.end());
  const SimTK::Rotation R_CI = Camera::calcX_CI(pose).R();
  double R[9];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R[3 * i + j] = R_CI[i][j];
  drawOverlay(image, all, R);
  return image;
}

}  // namespace sail
