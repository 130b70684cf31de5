#pragma once
/// @file
/// FlightRecord ↔ JSON (what `shc fly --json` and `shc replay --json` print), driven by
/// FlightRecord::Visit: one key per field, named as its SQL column. An absent optional is JSON
/// null, never 0; a non-finite double is the string "nan", "inf" or "-inf"; an actuator is its
/// name ("left", "right", "back", "tail", or "none" for −1); the parameters are the JSON object
/// the text holds. Numbers are written in the shortest form that reads back to the same double,
/// keys sorted, so two records print the same text exactly when their fields are equal.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/common/result.h"
#include "engine/shc/flight_record.h"

namespace shc::campaign {

/// Every field of `record`; the cost fields (those outside the content hash: synthesis_ms,
/// wall_ms) only if `include_cost`.
nlohmann::json FlightRecordToJson(const FlightRecord& record, bool include_cost = true);

/// The record FlightRecordToJson printed: the inverse for every field (a JSON-text field reads back
/// as the canonical dump of its value, which is the text the runner stores). Every key is required
/// but the cost fields (0 if absent); an unknown key, a wrong type or an unknown name is a
/// Diagnostic naming the key (`file` names the source, "" for none).
Result<FlightRecord> FlightRecordFromJson(const nlohmann::json& json, const std::string& file = "");

/// Names of the fields (without cost) whose values differ, e.g. {"t_detect_s", "outcome"}.
std::vector<std::string> DifferingFields(const FlightRecord& a, const FlightRecord& b);

}  // namespace shc::campaign
