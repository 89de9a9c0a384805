#pragma once
/// \file actuation_output.h
/// (A private header of sail::scenarios: it uses nlohmann::json, a private dependency.)
/// The actuation cost and the pointing statistics of a run in summary.json (issue 25 items 3
/// and 4; docs/scenarios.md "Actuation cost"), and their small figure plots/actuation.png.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sail/controllers/vane_actuation.h"
#include "sail/scenarios/run_output.h"
#include "sail/scenarios/scenario_config.h"
#include "sail/scenarios/scenario_runner.h"

namespace sail {

/// summary.json "actuation": per vane and in total the travel [deg] (per axis and both), seam
/// flips, rate-limited, saturated and torque-limited time [s], work [J], and the model used
/// (kinematic or the vane_actuator options).
nlohmann::json actuationJson(const ActuationRecord& record, const ScenarioConfig& config);

/// summary.json "pointing_error_deg".
nlohmann::json pointingJson(const PointingStats& p);

/// summary.json "cm_offset" (only written when the scenario gives one): the offsets.
nlohmann::json cmOffsetJson(const CmOffset& offset);

/// Bars of the travel per vane and axis and of the seam flips per vane into \p pngPath
/// (drawGnuplotFigure, complete PNG or nothing). Never throws.
FigureOutcome plotActuationFigure(const ActuationRecord& record, const std::string& title,
                                  const std::string& pngPath);

}  // namespace sail
