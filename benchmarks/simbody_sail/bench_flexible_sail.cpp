// Cost of the FlexibleSail force element (issue 4 item 6):
//  - one state-derivative evaluation (realize Acceleration after invalidating Stage::Position,
//    so the SRP loads, the forces and the modal derivatives are all recomputed) for N modes;
//  - 10 000 s of free vibration (SRP off) with 100 modes, RK-Merson at two accuracies.
// Synthetic models (synthetic_model.h) for the N sweep; with SAIL_MODEL_FILE=<model.h5> the
// same cases also run on that file's model.
#include <Simbody.h>
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <memory>
#include <string>

#include "sail/simbody_sail/flexible_sail.h"
#include "sail/simbody_sail/synthetic_model.h"

namespace {

struct Sim {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  SimTK::MobilizedBody::Free body;
  sail::FlexibleSail sail;
  SimTK::State state;
  Sim(const sail::ModalModel& m, const sail::FlexibleSailOptions& o)
      : body(sail::FlexibleSail::makeSailBody(matter.updGround(), m)), sail(forces, body, m, o) {
    state = system.realizeTopology();
    system.realizeModel(state);
  }
};

sail::ModalModel syntheticModel(int n) {
  sail::SyntheticSailParams p;
  p.numModes = n;
  p.meshDivisions = 6;
  return sail::makeSyntheticSailModel(p);
}

std::unique_ptr<sail::ModalModel> fileModel() {
  const char* path = std::getenv("SAIL_MODEL_FILE");
  if (!path || !*path) return nullptr;
  return std::make_unique<sail::ModalModel>(sail::readModalModel(path));
}

void initialMotion(Sim& S) {
  const int N = S.sail.getNumModes();
  Eigen::VectorXd eta(N), etaDot(N);
  for (int k = 0; k < N; ++k) {
    eta[k] = 0.05 * std::sin(1.0 + 3.0 * k);
    etaDot[k] = 0.05 * S.sail.getModel()->omega[k] * std::cos(2.0 + 5.0 * k);
  }
  S.sail.setEta(S.state, eta);
  S.sail.setEtaDot(S.state, etaDot);
  S.body.setUToFitAngularVelocity(S.state, SimTK::Vec3(1e-3, -2e-3, 5e-4));
}

void derivative(benchmark::State& bs, const sail::ModalModel& model) {
  sail::FlexibleSailOptions opt;
  opt.sun.s_I = Eigen::Vector3d(0.3, 0.2, 0.9).normalized();  // SRP and vanes on
  Sim S(model, opt);
  initialMotion(S);
  sail::VaneAngles a;
  a << 0.3, -0.2, 0.1, 0.4, -0.5, 0.2, 0.0, -0.3;
  S.sail.setVaneAngles(S.state, a);
  for (auto _ : bs) {
    S.state.invalidateAllCacheAtOrAbove(SimTK::Stage::Position);
    S.system.realize(S.state, SimTK::Stage::Acceleration);
    benchmark::DoNotOptimize(S.state.getZDot()[0]);
  }
  bs.counters["modes"] = model.numModes();
}

void BM_StateDerivative_Synthetic(benchmark::State& bs) {
  derivative(bs, syntheticModel(static_cast<int>(bs.range(0))));
}
BENCHMARK(BM_StateDerivative_Synthetic)
    ->Arg(10)
    ->Arg(50)
    ->Arg(100)
    ->Arg(300)
    ->Unit(benchmark::kMicrosecond);

// Reference point: the same realize on a bare free body with no force element.
void BM_StateDerivative_RigidBodyOnly(benchmark::State& bs) {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter(system);
  SimTK::GeneralForceSubsystem forces(system);
  SimTK::MobilizedBody::Free body(matter.updGround(), SimTK::Body::Rigid(SimTK::MassProperties(
                                                          1, SimTK::Vec3(0), SimTK::Inertia(1))));
  SimTK::State s = system.realizeTopology();
  for (auto _ : bs) {
    s.invalidateAllCacheAtOrAbove(SimTK::Stage::Position);
    system.realize(s, SimTK::Stage::Acceleration);
    benchmark::DoNotOptimize(s.getUDot()[0]);
  }
}
BENCHMARK(BM_StateDerivative_RigidBodyOnly)->Unit(benchmark::kMicrosecond);

void freeVibration(benchmark::State& bs, const sail::ModalModel& model, double accuracy) {
  sail::FlexibleSailOptions opt;
  opt.membraneSrp = opt.vaneForces = false;
  opt.numModes = std::min(100, model.numModes());
  for (auto _ : bs) {
    Sim S(model, opt);
    initialMotion(S);
    SimTK::RungeKuttaMersonIntegrator integ(S.system);
    integ.setAccuracy(accuracy);
    SimTK::TimeStepper ts(S.system, integ);
    ts.initialize(S.state);
    ts.stepTo(10000.0);
    bs.counters["steps"] = integ.getNumStepsTaken();
    bs.counters["realizations"] = integ.getNumRealizations();
  }
  bs.counters["modes"] = opt.numModes;
}

void BM_FreeVibration10000s_Synthetic100(benchmark::State& bs) {
  freeVibration(bs, syntheticModel(100), bs.range(0) == 6 ? 1e-6 : 1e-8);
}
BENCHMARK(BM_FreeVibration10000s_Synthetic100)
    ->Arg(6)
    ->Arg(8)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace

int main(int argc, char** argv) {
  if (auto m = fileModel()) {
    static const sail::ModalModel model = *m;
    for (int n : {10, 50, 100, 300}) {
      if (n > model.numModes()) continue;
      static std::vector<sail::ModalModel> truncated;
      truncated.push_back(model.truncated(n));
      const sail::ModalModel mt = truncated.back();
      benchmark::RegisterBenchmark(("BM_StateDerivative_File/" + std::to_string(n)).c_str(),
                                   [mt](benchmark::State& bs) { derivative(bs, mt); })
          ->Unit(benchmark::kMicrosecond);
    }
    for (double acc : {1e-6, 1e-8})
      benchmark::RegisterBenchmark(
          ("BM_FreeVibration10000s_File/acc" + std::to_string(int(-std::log10(acc)))).c_str(),
          [acc](benchmark::State& bs) { freeVibration(bs, model, acc); })
          ->Unit(benchmark::kMillisecond)
          ->Iterations(1);
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
