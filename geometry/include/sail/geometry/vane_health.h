#pragma once
/// \file vane_health.h
/// The health of each tip vane (issue 25, faults; docs/controllers.md "Faults"): what the
/// physical vane does (FlexibleSail: a stuck axis keeps its angle whatever is commanded, a lost
/// vane makes no force) and what the allocation knows (vane_allocation.h: it reallocates over
/// the healthy vanes). No dependency beyond the constants.

#include <array>

#include "sail/geometry/constants.h"

namespace sail {

/// The state of one vane. The numeric values are stored in the Simbody State (FlexibleSail's
/// vane-health discrete variable) and in checkpoints: do not renumber.
enum class VaneHealth {
  Healthy = 0,     ///< both angles follow the commands
  Stuck = 1,       ///< both angles frozen (at their angles when it stuck, or at given ones)
  Axis1Stuck = 2,  ///< alpha1 frozen, alpha2 follows the commands
  Axis2Stuck = 3,  ///< alpha2 frozen, alpha1 follows the commands
  Lost = 4,        ///< the vane makes no force at all
};

/// The health of vanes 1..4 (index 0..3).
using VaneHealthSet = std::array<VaneHealth, kNumVanes>;

/// All four vanes healthy.
inline VaneHealthSet allVanesHealthy() {
  return {VaneHealth::Healthy, VaneHealth::Healthy, VaneHealth::Healthy, VaneHealth::Healthy};
}

/// True if every vane of \p h is healthy.
inline bool allHealthy(const VaneHealthSet& h) {
  for (VaneHealth v : h)
    if (v != VaneHealth::Healthy) return false;
  return true;
}

/// True if angle \p axis (0: alpha1, 1: alpha2) of a vane in state \p h is frozen.
inline bool isAxisFrozen(VaneHealth h, int axis) {
  return h == VaneHealth::Stuck || (h == VaneHealth::Axis1Stuck && axis == 0) ||
         (h == VaneHealth::Axis2Stuck && axis == 1);
}

}  // namespace sail
