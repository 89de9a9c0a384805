// Regression test for Debian's Simbody 3.7 built without -DNDEBUG: StateImpl.h's cache-entry
// bookkeeping has members that exist only when NDEBUG is undefined, so a translation unit that
// includes Simbody with -DNDEBUG and touches Z variables or cache entries segfaults in
// realizeTopology(). This file is compiled with the project's Release flags plus
// sail_simbody_deps (cmake/SailDependencies.cmake), which undefines NDEBUG again; without that
// workaround the test below crashes (checked by hand: signal 11 with -DNDEBUG).
#include <Simbody.h>
#include <gtest/gtest.h>

#include <cmath>

#ifdef NDEBUG
#error "sail_simbody_deps must undefine NDEBUG for Simbody-including files"
#endif

using namespace SimTK;

namespace {

// z' = -z on four Z variables, plus a lazy cache entry: the state layout paths that differ.
class DecayImpl : public Force::Custom::Implementation {
 public:
  explicit DecayImpl(GeneralForceSubsystem& forces) : forces_(forces) {}
  void calcForce(const State& s, Vector_<SpatialVec>&, Vector_<Vec3>&, Vector&) const override {
    getTwiceZ0(s);
  }
  Real calcPotentialEnergy(const State&) const override { return 0; }
  void realizeTopology(State& s) const override {
    z0_ = forces_.allocateZ(s, Vector(4, 0.5));
    cache_ = forces_.allocateLazyCacheEntry(s, Stage::Position, new Value<Real>(0));
  }
  void realizeAcceleration(const State& s) const override {
    for (int i = 0; i < 4; ++i) forces_.updZDot(s)[z0_ + i] = -forces_.getZ(s)[z0_ + i];
  }
  Real getTwiceZ0(const State& s) const {
    if (!forces_.isCacheValueRealized(s, cache_)) {
      Value<Real>::updDowncast(forces_.updCacheEntry(s, cache_)) = 2 * forces_.getZ(s)[z0_];
      forces_.markCacheValueRealized(s, cache_);
    }
    return Value<Real>::downcast(forces_.getCacheEntry(s, cache_));
  }

 private:
  GeneralForceSubsystem& forces_;
  // Indices are fixed at topology time; Simbody's own Custom forces keep them like this.
  mutable ZIndex z0_;
  mutable CacheEntryIndex cache_;
};

}  // namespace

TEST(Toolchain, SimbodyStateLayoutMatchesLibrary) {
  MultibodySystem system;
  SimbodyMatterSubsystem matter(system);
  GeneralForceSubsystem forces(system);
  Body::Rigid bodyInfo(MassProperties(2.0, Vec3(0), UnitInertia(1.0, 2.0, 3.0)));
  MobilizedBody::Free body(matter.Ground(), Transform(), bodyInfo, Transform());
  auto* impl = new DecayImpl(forces);
  Force::Custom decay(forces, impl);
  State state = system.realizeTopology();  // the crash site when layouts disagree
  ASSERT_EQ(state.getNZ(), 4);
  body.setUToFitAngularVelocity(state, Vec3(0.1, 0.0, 0.0));
  RungeKuttaMersonIntegrator integ(system);
  integ.setAccuracy(1e-10);
  TimeStepper ts(system, integ);
  ts.initialize(state);
  ts.stepTo(1.0);
  const State& s = integ.getState();
  // z(t) = 0.5 exp(-t); RK-Merson at 1e-10 is far better than 1e-8 here.
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(s.getZ()[i], 0.5 * std::exp(-1.0), 1e-8);
  system.realize(s, Stage::Dynamics);
  EXPECT_NEAR(impl->getTwiceZ0(s), std::exp(-1.0), 1e-8);
  // Torque-free spin about a principal axis: rate unchanged.
  EXPECT_NEAR(body.getBodyAngularVelocity(s)[0], 0.1, 1e-12);
}
