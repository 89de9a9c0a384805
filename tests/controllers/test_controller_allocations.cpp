// Heap allocations of CollocatedController::update (issue 28): none per update once the
// controller runs, for every law, with the estimator and with sensor noise, as long as the
// allocation takes its closed-form path (the NLopt fallback allocates inside NLopt).
//
// This executable replaces malloc and friends (ELF interposition: the shared libraries, Eigen,
// libstdc++'s operator new and NLopt all come here) with counting wrappers around glibc's
// __libc_* functions. Under AddressSanitizer, which owns malloc itself, the test is skipped.
#include <Simbody.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>
#include <string>
#include <vector>

#include "sail/controllers/controllers.h"
#include "sail/geometry/constants.h"
#include "sail/simbody_sail/synthetic_model.h"

#if defined(__SANITIZE_ADDRESS__)
#define SAIL_COUNT_ALLOCATIONS 0
#else
#define SAIL_COUNT_ALLOCATIONS 1
#endif

namespace {
std::atomic<long> gAllocations{0};
}

#if SAIL_COUNT_ALLOCATIONS
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) {
  gAllocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
void* calloc(std::size_t k, std::size_t n) {
  gAllocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(k, n);
}
void* realloc(void* p, std::size_t n) {
  gAllocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
void* memalign(std::size_t a, std::size_t n) {
  gAllocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(a, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) { return memalign(a, n); }
int posix_memalign(void** out, std::size_t a, std::size_t n) {
  *out = memalign(a, n);
  return *out ? 0 : 12;  // ENOMEM
}
void free(void* p) { __libc_free(p); }
}
#endif

namespace {

struct Rig {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  SimTK::MobilizedBody::Free body;
  sail::FlexibleSail sail;
  sail::CollocatedController* controller = nullptr;  // owned by system
  SimTK::State state;

  Rig(const sail::ModalModel& model, const sail::ControllerOptions& co)
      : body(sail::FlexibleSail::makeSailBody(matter.updGround(), model)),
        sail(forces, body, model) {
    controller = new sail::CollocatedController(sail, co);
    system.addEventHandler(controller);
    state = system.realizeTopology();
    system.realizeModel(state);
  }
};

TEST(ControllerAllocations, CounterSeesEigenAndStandardLibrary) {
  if (!SAIL_COUNT_ALLOCATIONS) GTEST_SKIP() << "AddressSanitizer owns malloc";
  const long before = gAllocations.load();
  {
    std::vector<double> v(100, 1.0);
    Eigen::VectorXd x = Eigen::VectorXd::Ones(100);
    EXPECT_GT(v[0] + x[0], 0.0);
  }
  EXPECT_GE(gAllocations.load() - before, 2);
}

// A slowly turning sail with the paper's 60/-60/-45 degree target: most vanes saturate.
void expectNoAllocationPerUpdate(sail::ControllerType type, bool estimator, bool noise) {
  sail::SyntheticSailParams p;
  p.numModes = 30;
  const sail::ModalModel model = sail::makeSyntheticSailModel(p);
  sail::ControllerOptions co;
  co.type = type;
  co.exactTrajectoryVelocity = !estimator;
  if (noise) {
    co.noise.attitudeSigma = 1e-5;
    co.noise.rateSigma = 1e-7;
  }
  co.q_IB_desired = sail::calcQuaternionFromEuler123(
      Eigen::Vector3d(sail::kPi / 3, -sail::kPi / 3, -sail::kPi / 4));
  Rig rig(model, co);
  int closedFormUpdates = 0, counted = 0;
  const int kUpdates = 200;
  for (int k = 0; k < kUpdates; ++k) {
    rig.state.updTime() = 0.1 * k;
    rig.body.setQToFitRotation(rig.state, SimTK::Rotation(1e-3 * k, SimTK::XAxis));
    rig.body.setUToFitAngularVelocity(rig.state, SimTK::Vec3(0, 1e-5 * k, 0));
    rig.system.realize(rig.state, SimTK::Stage::Velocity);  // Simbody's own work, not counted
    const long before = gAllocations.load();
    rig.controller->update(rig.state);
    const long made = gAllocations.load() - before;
    const sail::ControllerUpdate& u = rig.controller->getLastUpdate();
    if (k < 2 || u.closedFormVanes < sail::kNumVanes) continue;  // first calls size scratch data
    ++closedFormUpdates;
    ++counted;
    EXPECT_EQ(made, 0) << "update " << k << " allocated " << made << " times";
  }
  EXPECT_GE(closedFormUpdates, kUpdates * 9 / 10) << "the closed form should be the rule";
  EXPECT_GT(counted, 0);
}

TEST(ControllerAllocations, NonePerUpdateForEveryLaw) {
  if (!SAIL_COUNT_ALLOCATIONS) GTEST_SKIP() << "AddressSanitizer owns malloc";
  expectNoAllocationPerUpdate(sail::ControllerType::Attitude, false, false);
  expectNoAllocationPerUpdate(sail::ControllerType::Av1, false, false);
  expectNoAllocationPerUpdate(sail::ControllerType::Av2, false, false);
}

TEST(ControllerAllocations, NoneWithEstimatorAndNoise) {
  if (!SAIL_COUNT_ALLOCATIONS) GTEST_SKIP() << "AddressSanitizer owns malloc";
  expectNoAllocationPerUpdate(sail::ControllerType::Av2, true, true);
}

}  // namespace
