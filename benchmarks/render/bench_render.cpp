// Frames per second of sail::Renderer at 1280x720 on the paper's sail mesh (30 divisions per
// quadrant leg: 3600 membrane triangles, docs/theory.md section 4), drawn from the FlexibleSail
// decorations of a deformed state, with and without writing the PNG (level 1, no filter).
#include <benchmark/benchmark.h>

#include <filesystem>

#include "sail/render/renderer.h"
#include "sail/render/sail_view.h"
#include "sail/simbody_sail/synthetic_model.h"

namespace {

struct Fixture {
  sail::ModalModel model;
  std::unique_ptr<sail::SailView> view;
  Fixture()
      : model([] {
          sail::SyntheticSailParams p;
          p.numModes = 10;
          p.meshDivisions = 30;
          return sail::makeSyntheticSailModel(p);
        }()) {
    view = std::make_unique<sail::SailView>(model, -1, 20.0);
    sail::StateRecord r;
    r.eta = Eigen::VectorXd::LinSpaced(model.numModes(), 1.0, -0.5);
    r.etaDot = Eigen::VectorXd::Zero(model.numModes());
    r.alpha << 0.3, 0.1, -0.2, 0.4, 0.5, -0.3, 0.0, 0.2;
    view->setRecord(r);
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void runRender(benchmark::State& st, bool png, int supersample) {
  Fixture& f = fixture();
  sail::RenderOptions options;
  options.supersample = supersample;
  sail::Renderer renderer(options);
  const sail::Camera camera = f.view->makeCamera(sail::Camera::Mode::FixedInGround, 1280, 720);
  const sail::Overlay overlay = f.view->makeOverlay("attitude", "bench");
  const std::string path =
      (std::filesystem::temp_directory_path() / "sail_bench_frame.png").string();
  renderer.render(f.view->updSystem(), f.view->updState(), camera, overlay);  // warm-up
  for (auto _ : st) {
    sail::Image im = renderer.render(f.view->updSystem(), f.view->updState(), camera, overlay);
    if (png) sail::writePng(im, path);
    benchmark::DoNotOptimize(im.rgba.data());
  }
  st.counters["fps"] =
      benchmark::Counter(static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
  st.counters["triangles"] = static_cast<double>(f.model->triangles.rows());
}

void BM_Render1280x720_AA2(benchmark::State& st) { runRender(st, false, 2); }
void BM_RenderAndPng1280x720_AA2(benchmark::State& st) { runRender(st, true, 2); }
void BM_Render1280x720_NoAA(benchmark::State& st) { runRender(st, false, 1); }

}  // namespace

BENCHMARK(BM_Render1280x720_AA2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RenderAndPng1280x720_AA2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Render1280x720_NoAA)->Unit(benchmark::kMillisecond)->UseRealTime();
