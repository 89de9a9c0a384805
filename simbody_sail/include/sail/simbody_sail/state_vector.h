#pragma once
/// \file state_vector.h
/// One discrete variable of the State holding a SimTK::Vector, owned by a force-free element of
/// a GeneralForceSubsystem: the memory of a controller (the built-in ones, Python's) or a held
/// command (a steering law's), kept in the State so that a checkpoint saves it and a run can be
/// resumed from it. The variable invalidates only Stage::Report: nothing in the dynamics reads
/// it directly.

#include <Simbody.h>

namespace sail {

/// Force::Custom implementation with no force: give it to SimTK::Force::Custom(forces, element)
/// (the subsystem takes ownership); the variable is allocated in realizeTopology with \p initial.
class StateVectorElement : public SimTK::Force::Custom::Implementation {
 public:
  StateVectorElement(SimTK::SubsystemIndex sub, SimTK::Vector initial)
      : sub_(sub), initial_(std::move(initial)) {}
  void calcForce(const SimTK::State&, SimTK::Vector_<SimTK::SpatialVec>&,
                 SimTK::Vector_<SimTK::Vec3>&, SimTK::Vector&) const override {}
  SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0; }
  void realizeTopology(SimTK::State& s) const override {
    ix_ = s.allocateDiscreteVariable(sub_, SimTK::Stage::Report,
                                     new SimTK::Value<SimTK::Vector>(initial_));
  }
  // The variable was allocated above with this type: a static cast is exact (no RTTI lookup,
  // which would cost a dynamic_cast on every access).
  const SimTK::Vector& get(const SimTK::State& s) const {
    return static_cast<const SimTK::Value<SimTK::Vector>&>(s.getDiscreteVariable(sub_, ix_)).get();
  }
  SimTK::Vector& upd(SimTK::State& s) const {
    return static_cast<SimTK::Value<SimTK::Vector>&>(s.updDiscreteVariable(sub_, ix_)).upd();
  }
  bool allocated() const { return ix_.isValid(); }

 private:
  const SimTK::SubsystemIndex sub_;
  const SimTK::Vector initial_;
  mutable SimTK::DiscreteVariableIndex ix_;
};

}  // namespace sail
