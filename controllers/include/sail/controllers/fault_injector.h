#pragma once
/// \file fault_injector.h
/// Applies vane faults (faults.h) to the physical vanes of a FlexibleSail at their times: a
/// Simbody scheduled event at each fault time sets the vane's health in the State (and, for
/// stuck_at, first drives the vane to the given angles), so the integrator restarts there and
/// the force discontinuity falls on a step boundary. From then on FlexibleSail keeps the frozen
/// angles whatever is commanded and gives a lost vane no force; a CollocatedController reads the
/// health at its next update. The handler keeps no memory (what it did is in the State), so a
/// run resumed from a checkpoint continues correctly. Sensor faults in the list are ignored here.

#include <Simbody.h>

#include <vector>

#include "sail/controllers/faults.h"
#include "sail/simbody_sail/flexible_sail.h"

namespace sail {

class FaultInjector : public SimTK::ScheduledEventHandler {
 public:
  /// \p sail must outlive the handler. Throws sail::InputError for an invalid vane fault
  /// (validateFaults without a duration bound).
  FaultInjector(const FlexibleSail& sail, std::vector<FaultSpec> faults);

  /// The earliest time of a vane fault not yet applied at the State's time (or at it, when
  /// \p includeCurrentTime); infinity when none is left.
  SimTK::Real getNextEventTime(const SimTK::State& state, bool includeCurrentTime) const override;
  /// Applies every vane fault due at the State's time.
  void handleEvent(SimTK::State& state, SimTK::Real accuracy, bool& shouldTerminate) const override;

  /// Applies \p fault to \p state now (tests, and handleEvent).
  static void apply(const FlexibleSail& sail, const FaultSpec& fault, SimTK::State& state);

 private:
  const FlexibleSail& sail_;
  std::vector<FaultSpec> faults_;  // vane faults only
};

}  // namespace sail
