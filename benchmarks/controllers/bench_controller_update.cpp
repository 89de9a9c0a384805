// Google Benchmark of one full CollocatedController update on a FlexibleSail (Simbody State
// read, sensors, law, 4-vane allocation, discrete variables written).
#include <Simbody.h>
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>

#include "sail/controllers/controllers.h"
#include "sail/geometry/constants.h"
#include "sail/simbody_sail/synthetic_model.h"

namespace {

// Args: modes, controller type (0 attitude, 1 av1, 2 av2), and for the _Nlopt variant the
// allocation without its closed form (VaneAllocationOptions::closedForm = false), the path of
// every update before issue 28. Counter closed_form: fraction of vanes solved in closed form.
void runControllerUpdate(benchmark::State& st, bool closedForm) {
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
  co.allocation.closedForm = closedForm;
  co.q_IB_desired = sail::calcQuaternionFromEuler123(
      Eigen::Vector3d(sail::kPi / 3, -sail::kPi / 3, -sail::kPi / 4));
  auto* controller = new sail::CollocatedController(sail, co);
  system.addEventHandler(controller);
  SimTK::State s = system.realizeTopology();
  system.realizeModel(s);
  int k = 0;
  long closedVanes = 0;
  for (auto _ : st) {
    // A slowly turning sail, so that the Sun vector and the demand change between updates.
    s.updTime() = 0.1 * k;
    body.setQToFitRotation(s, SimTK::Rotation(1e-4 * k, SimTK::XAxis));
    ++k;
    controller->update(s);
    benchmark::DoNotOptimize(controller->getLastUpdate().alpha);
    closedVanes += controller->getLastUpdate().closedFormVanes;
  }
  st.counters["closed_form"] =
      static_cast<double>(closedVanes) / (sail::kNumVanes * std::max<double>(1.0, k));
}

void BM_ControllerUpdateSimbody(benchmark::State& st) { runControllerUpdate(st, true); }
void BM_ControllerUpdateSimbody_Nlopt(benchmark::State& st) { runControllerUpdate(st, false); }
BENCHMARK(BM_ControllerUpdateSimbody)->Args({20, 0})->Args({20, 2})->Args({100, 2});
BENCHMARK(BM_ControllerUpdateSimbody_Nlopt)->Args({100, 2});

}  // namespace
