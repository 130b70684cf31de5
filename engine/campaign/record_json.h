#pragma once
/// @file
/// FlightRecord ↔ JSON (what `shc fly --json` and `shc replay --json` print). An absent optional
/// is JSON null, never 0; numbers are written in the shortest form that reads back to the same
/// double, keys sorted, so two records print the same text exactly when their fields are equal.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/shc/flight_record.h"

namespace shc::campaign {

/// Every field of `record`; the cost fields (synthesis_ms, wall_ms) only if `include_cost`.
nlohmann::json FlightRecordToJson(const FlightRecord& record, bool include_cost = true);

/// Names of the fields (without cost) whose values differ, e.g. {"t_detect", "outcome"}.
std::vector<std::string> DifferingFields(const FlightRecord& a, const FlightRecord& b);

}  // namespace shc::campaign
