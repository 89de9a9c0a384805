#pragma once
/// \file scenario_faults.h
/// The scenario key `faults:` (issue 25 item 2; docs/scenarios.md "Faults"): a list of
/// {vane, kind, time_s, angles_deg | axis | bias_deg}, parsed and checked here (kept apart from
/// scenario_config.cpp so that other scenario keys merge without conflicts), and its echo in
/// summary.json.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sail/controllers/faults.h"

namespace YAML {
class Node;
}

namespace sail {

/// Parses the `faults` list \p node of scenario \p source for a run of \p duration [s]. Each
/// entry is a mapping with `kind` (faultKinds()) and `time_s` [s, 0 <= time_s < duration];
/// vane faults need `vane` (1..4); `stuck_at` needs `angles_deg` [alpha1, alpha2] in
/// [-90, 90] deg, `axis_stuck` needs `axis` (1 or 2), `attitude_bias` needs `bias_deg`
/// [b1, b2, b3] (a rotation vector in body axes). Throws sail::InputError "<source>: key
/// 'faults[i].<key>' = <value>: <why>" for a missing, unknown or invalid key.
std::vector<FaultSpec> parseFaults(const YAML::Node& node, const std::string& source,
                                   double duration);

/// The list as summary.json echoes it (degrees, the scenario's key names).
nlohmann::json faultsJson(const std::vector<FaultSpec>& faults);

}  // namespace sail
