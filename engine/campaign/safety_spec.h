#pragma once
/// @file
/// The `[safety]` section of a campaign spec: the thresholds that judge each flight's survival,
/// mission and recovery (engine/shc/safety_limits.h, docs/outcomes.md). Every key is optional;
/// an absent one takes the flight's envelope or scene value. Keys, units and bounds:
///   goal_tolerance_m         (0, 1000] m     mission: within this of the goal
///   deadline_s               (0, 86400] s    mission: goal reached (and kept to the end) by then
///   corridor_half_width_m    (0, 1000] m     survival: distance from the path
///   max_attitude_rad         (0, 3.2] rad    survival: |roll|, |pitch|
///   min_rotor_speed_fraction [0, 1]          survival: main-rotor speed / nominal
///   saturation_window_s      (0, 86400] s    survival: a clipped run this long to the end
///   recovery_tolerance_m     (0, 1000] m     recovery: within this of the reference
///   hold_time_s              [0, 86400] s    recovery: kept within tolerance this long
/// Bad values are Diagnostics (file, line, column, `safety.<key>`, rule), like every spec key.
/// Thread-safe (no state).

#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>
#include <toml++/toml.h>

#include "engine/common/result.h"
#include "engine/shc/safety_limits.h"

namespace shc::campaign {

/// Reads the `[safety]` table into `limits`, appending one Diagnostic per broken rule.
void ReadSafetySection(const toml::table& table, const std::string& file, std::vector<Diagnostic>* errors,
                       SafetyLimits* limits);

/// The keys set in `limits` (for the resolved spec and its hash); an empty object when none is set.
nlohmann::json SafetyJson(const SafetyLimits& limits);

/// True when any key is set (a spec without `[safety]` keeps its spec hash).
bool AnySafetyLimit(const SafetyLimits& limits);

}  // namespace shc::campaign
