#pragma once
// The sampled-loop parts of spillover_analysis (--discrete, --min-rate; docs/controllers.md,
// "The sampled loop"): private to that executable.
#include <string>

#include "sail/common/choices.h"
#include "sail/scenarios/scenario_config.h"

namespace sail::spillover {

/// How the vane allocation enters the loop: `linearised` (the vane forces' Jacobian at the hold
/// of the target, normal components included) or `exact` (the demand achieved, nothing else).
enum class AllocationModel { Linearised, Exact };
const ChoiceTable<AllocationModel>& allocationModels();

/// `--discrete --rate-hz R --json FILE`: per controller and mode count the z-plane eigenvalues,
/// the largest |z|, stable or not, the margins of each loop broken at a vane force input; the
/// loop responses as CSV and the Bode and Nyquist figures in \p outDir/plots.
void analyseDiscrete(const ScenarioConfig& c, double rateHz, const std::string& outDir,
                     const std::string& jsonPath, AllocationModel allocation);

/// `--min-rate --json FILE`: per controller and mode count the lowest stable control rate.
void analyseMinRate(const ScenarioConfig& c, const std::string& jsonPath,
                    AllocationModel allocation);

}  // namespace sail::spillover
