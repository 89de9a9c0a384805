#include "sail/controllers/fault_injector.h"

#include <cmath>
#include <limits>

namespace sail {

FaultInjector::FaultInjector(const FlexibleSail& sail, std::vector<FaultSpec> faults)
    : sail_(sail) {
  for (FaultSpec& f : faults)
    if (isVaneFault(f.kind)) faults_.push_back(std::move(f));
  validateFaults(faults_, std::numeric_limits<double>::infinity(), "FaultInjector:");
}

SimTK::Real FaultInjector::getNextEventTime(const SimTK::State& state,
                                            bool includeCurrentTime) const {
  const double t = state.getTime();
  double next = SimTK::Infinity;
  for (const FaultSpec& f : faults_)
    if (f.time > t || (includeCurrentTime && f.time == t)) next = std::min(next, f.time);
  return next;
}

void FaultInjector::apply(const FlexibleSail& sail, const FaultSpec& f, SimTK::State& state) {
  if (!isVaneFault(f.kind)) return;
  VaneHealthSet health = sail.getVaneHealth(state);
  const size_t i = static_cast<size_t>(f.vane - 1);
  if (f.kind == FaultKind::StuckAt) {  // driven to the given angles, then frozen there
    health[i] = VaneHealth::Healthy;
    sail.setVaneHealth(state, health);
    VaneAngles a = sail.getVaneAngles(state);
    a.segment<2>(2 * static_cast<int>(i)) = f.angles;
    sail.setVaneAngles(state, a);
  }
  health[i] = healthOf(f);
  sail.setVaneHealth(state, health);
}

void FaultInjector::handleEvent(SimTK::State& state, SimTK::Real, bool& shouldTerminate) const {
  shouldTerminate = false;
  const double t = state.getTime();
  // The TimeStepper stops at the scheduled time itself; a relative 1e-9 absorbs round-off.
  const double window = 1e-9 * std::max(1.0, std::abs(t));
  for (const FaultSpec& f : faults_)
    if (std::abs(f.time - t) <= window) apply(sail_, f, state);
}

}  // namespace sail
