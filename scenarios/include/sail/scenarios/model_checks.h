#pragma once
/// \file model_checks.h
/// Plausibility checks of a modal model before a run (docs/reliability.md, "Runs and
/// outputs"). The model reader already checks shapes, finiteness and the contract's invariants;
/// these catch models that are valid but physically absurd (a scaled B_hat, a mode at MHz, a
/// damping ratio of 1e12), which would otherwise run to nonsense or hang the integrator.

#include <string>

#include "sail/modal_model/modal_model.h"

namespace sail {

/// Bounds used by checkModelPlausibility (see docs/reliability.md for their justification).
struct PlausibilityLimits {
  double maxFrequencyHz = 1e4;   ///< highest natural frequency accepted [Hz]
  double maxDampingRatio = 1.0;  ///< zeta_k in [0, maxDampingRatio]
  /// Mass-normalised shapes (phi^T M phi = 1): a point whose modal displacement is |phi| has an
  /// effective modal mass 1/|phi|^2; it is required to be at least this fraction of the total
  /// mass, i.e. |phi| <= 1 / sqrt(fraction * m) for B_hat, S_U, S_b1_tip, S_s1 and Phi_nodes.
  double minEffectiveMassFraction = 1e-6;
};

/// Throws sail::InputError "<source>: implausible model: dataset '<name>' ..." naming the
/// mode, the value and the bound, for the first \p modes modes.
void checkModelPlausibility(const ModalModel& model, int modes, const std::string& source,
                            const PlausibilityLimits& limits = {});

}  // namespace sail
