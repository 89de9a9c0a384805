// Google Benchmark of one full CollocatedController update on a FlexibleSail (Simbody State
// read, sensors, law, 4-vane allocation, discrete variables written).
#include <Simbody.h>
#include <benchmark/benchmark.h>

#include <cmath>

#include "sail/controllers/controllers.h"
#include "sail/simbody_sail/synthetic_model.h"

namespace {

void BM_ControllerUpdateSimbody(benchmark::State& st) {
  sail::SyntheticSailParams p;
  p.numModes = static_cast<int>(st.range(0));
  const sail::ModalModel model = sail::makeSyntheticSailModel(p);
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter(system);
  SimTK::GeneralForceSubsystem forces(system);
  SimTK::MobilizedBody::Free body = sail::FlexibleSail::makeSailBody(matter.updGround(), model);
  sail::FlexibleSail sail(forces, body, model);
  sail::ControllerOptions co;
  co.type = static_cast<sail::ControllerType>(st.range(1));
  co.q_IB_desired =
      sail::calcQuaternionFromEuler123(Eigen::Vector3d(M_PI / 3, -M_PI / 3, -M_PI / 4));
  auto* controller = new sail::CollocatedController(sail, co);
  system.addEventHandler(controller);
  SimTK::State s = system.realizeTopology();
  system.realizeModel(s);
  int k = 0;
  for (auto _ : st) {
    // A slowly turning sail, so that the Sun vector and the demand change between updates.
    s.updTime() = 0.1 * k;
    body.setQToFitRotation(s, SimTK::Rotation(1e-4 * k, SimTK::XAxis));
    ++k;
    controller->update(s);
    benchmark::DoNotOptimize(controller->getLastUpdate().alpha);
  }
}
BENCHMARK(BM_ControllerUpdateSimbody)->Args({20, 0})->Args({20, 2})->Args({100, 2});

}  // namespace
