// Google Benchmark of the vane allocation (warm and cold) and of one controller update.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "sail/controllers/control.h"
#include "sail/controllers/vane_allocation.h"
#include "sail/geometry/constants.h"

namespace {

struct Case {
  Eigen::Vector3d s;
  Eigen::Vector2d fc;
};

std::vector<Case> randomCases(int n, double scale) {
  std::mt19937_64 rng(42);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(-1, 1);
  const double F = 2 * sail::kSolarPressure1AU * sail::kPaperVaneArea;
  std::vector<Case> cs;
  for (int i = 0; i < n; ++i)
    cs.push_back({Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized(),
                  Eigen::Vector2d(scale * F * u(rng), scale * F * u(rng))});
  return cs;
}

// Warm: the demand and the Sun move a little between solves (10 Hz control of a slow sail).
void BM_VaneSolveWarm(benchmark::State& state) {
  sail::VaneAllocator alloc;
  const double F = alloc.getMaxForce();
  Eigen::Vector2d prev = Eigen::Vector2d::Zero();
  long k = 0;
  int fallbacks = 0;
  for (auto _ : state) {
    const double th = 1e-3 * static_cast<double>(k++);
    const Eigen::Vector3d s(0.3 * std::sin(0.1 * th), 0.2 * std::cos(0.13 * th), 1.0);
    const Eigen::Vector2d fc(F * 0.3 * std::cos(th), F * (-0.5 + 0.3 * std::sin(th)));
    const sail::VaneSolution sol = alloc.solve(s.normalized(), fc, prev);
    prev = sol.alpha;
    fallbacks += sol.usedFallback;
    benchmark::DoNotOptimize(prev);
  }
  state.counters["fallback_fraction"] = static_cast<double>(fallbacks) / static_cast<double>(k);
}
BENCHMARK(BM_VaneSolveWarm);

// Warm start from an unrelated previous solution (worst case for the warm path).
void BM_VaneSolveWarmRandom(benchmark::State& state) {
  sail::VaneAllocator alloc;
  const std::vector<Case> cs = randomCases(1000, static_cast<double>(state.range(0)) / 10.0);
  Eigen::Vector2d prev = Eigen::Vector2d::Zero();
  std::size_t i = 0;
  long n = 0, fallbacks = 0;
  for (auto _ : state) {
    const Case& c = cs[i++ % cs.size()];
    const sail::VaneSolution sol = alloc.solve(c.s, c.fc, prev);
    prev = sol.alpha;
    fallbacks += sol.usedFallback;
    ++n;
    benchmark::DoNotOptimize(prev);
  }
  state.counters["fallback_fraction"] = static_cast<double>(fallbacks) / static_cast<double>(n);
}
BENCHMARK(BM_VaneSolveWarmRandom)->Arg(5)->Arg(16);

void BM_VaneSolveCold(benchmark::State& state) {
  sail::VaneAllocator alloc;
  const std::vector<Case> cs = randomCases(1000, 0.7);
  std::size_t i = 0;
  for (auto _ : state) {
    const Case& c = cs[i++ % cs.size()];
    benchmark::DoNotOptimize(alloc.solveCold(c.s, c.fc));
  }
}
BENCHMARK(BM_VaneSolveCold);

// One full controller update without Simbody: sensors, law, 4-vane allocation (N = 20).
void BM_ControllerUpdatePure(benchmark::State& state) {
  const int N = static_cast<int>(state.range(0));
  sail::ControlModel m = sail::ControlModel::fromConventions(
      150 / std::sqrt(2.0), 390.5376, Eigen::Vector3d(196253.5, 196253.5, 390514.9).asDiagonal());
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g;
  m.omega = Eigen::VectorXd::LinSpaced(N, 0.06, 1.0);
  m.zeta = Eigen::VectorXd::Zero(N);
  m.B_hat = Eigen::MatrixXd::NullaryExpr(N, 8, [&] { return 0.05 * g(rng); });
  m.S_U = Eigen::MatrixXd::NullaryExpr(3, N, [&] { return 0.01 * g(rng); });
  m.S_Theta = Eigen::MatrixXd::NullaryExpr(3, N, [&] { return 1e-4 * g(rng); });
  sail::Allocator alloc;
  sail::SensorInput in;
  in.q_IB_desired = sail::calcQuaternionFromEuler123(
      Eigen::Vector3d(sail::kPi / 3, -sail::kPi / 3, -sail::kPi / 4));
  in.eta = Eigen::VectorXd::Constant(N, 1e-3);
  in.etaDot = Eigen::VectorXd::Constant(N, 1e-4);
  in.w_IB_B = Eigen::Vector3d(1e-4, -2e-4, 5e-5);
  const sail::Gains gains;
  Eigen::Matrix<double, 8, 1> alpha = Eigen::Matrix<double, 8, 1>::Zero();
  long k = 0;
  for (auto _ : state) {
    in.q_IB =
        sail::calcQuaternionFromEuler123(Eigen::Vector3d(1e-4 * static_cast<double>(k), 0, 0));
    ++k;
    const sail::Measurements meas = sail::calcMeasurements(m, in);
    const sail::Vector8d z =
        sail::calcControlLaw(sail::ControllerType::Av2, m, gains, meas, in.v_IB_B);
    const sail::AllocationResult r =
        alloc.allocate(Eigen::Vector3d(0.1, 0.2, 0.97).normalized(), z, alpha, 0.1);
    alpha = r.alpha;
    benchmark::DoNotOptimize(alpha);
  }
}
BENCHMARK(BM_ControllerUpdatePure)->Arg(20)->Arg(100);

}  // namespace

BENCHMARK_MAIN();
