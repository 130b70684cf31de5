#include "engine/campaign/record_json.h"

#include <cmath>
#include <optional>

namespace shc::campaign {
namespace {

using Json = nlohmann::json;

// JSON has no NaN or infinity: a non-finite number is written as its name (a string), so it is
// never confused with null (absent).
Json Number(double v) {
  if (std::isfinite(v)) return v;
  return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
}
template <class T>
Json Optional(const std::optional<T>& v) {
  if (!v) return nullptr;
  if constexpr (std::is_same_v<T, double>) {
    return Number(*v);
  } else {
    return *v;
  }
}

}  // namespace

Json FlightRecordToJson(const FlightRecord& r, bool include_cost) {
  Json j;
  j["flight_index"] = r.flight_index;
  j["arm"] = r.arm;
  j["seed"] = r.seed;
  j["parameters"] = Json::parse(r.parameters_json, nullptr, /*allow_exceptions=*/false);
  if (j["parameters"].is_discarded()) j["parameters"] = r.parameters_json;
  j["fault_actuator"] = r.fault_actuator;
  j["fault_kind"] = r.fault_kind;
  j["t_fault"] = Optional(r.t_fault);
  j["fault_lambda"] = Optional(r.fault_lambda);
  j["fault_bias"] = Optional(r.fault_bias);
  j["outcome"] = FlightOutcomeName(r.outcome);
  j["message"] = r.message;
  j["flight_time_s"] = Number(r.flight_time_s);
  j["detected"] = r.detected;
  j["t_alarm"] = Optional(r.t_alarm);
  j["t_detect"] = Optional(r.t_detect);
  j["detection_delay_s"] = Optional(r.detection_delay_s);
  j["false_alarm"] = r.false_alarm;
  j["false_alarm_count"] = r.false_alarm_count;
  j["wssr_max_pre_onset"] = Optional(r.wssr_max_pre_onset);
  j["wssr_max_post_onset"] = Optional(r.wssr_max_post_onset);
  j["isolated_actuator"] = r.isolated_actuator;
  j["t_isolate"] = Optional(r.t_isolate);
  j["lambda_hat"] = Optional(r.lambda_hat);
  j["bias_hat"] = Optional(r.bias_hat);
  j["replanned"] = r.replanned;
  j["replans"] = r.replans;
  j["in_safety_region_at_detection"] = Optional(r.in_safety_region_at_detection);
  j["reference_reachable"] = Optional(r.reference_reachable);
  j["min_clearance_m"] = Optional(r.min_clearance_m);
  j["max_tracking_error_m"] = Optional(r.max_tracking_error_m);
  j["final_position_error_m"] = Optional(r.final_position_error_m);
  j["time_saturated_s"] = Number(r.time_saturated_s);
  if (include_cost) {
    j["synthesis_ms"] = Number(r.synthesis_ms);
    j["wall_ms"] = Number(r.wall_ms);
  }
  return j;
}

std::vector<std::string> DifferingFields(const FlightRecord& a, const FlightRecord& b) {
  const Json ja = FlightRecordToJson(a, false), jb = FlightRecordToJson(b, false);
  std::vector<std::string> out;
  for (const auto& [key, value] : ja.items()) {
    // Compare the printed text: shortest round-trip doubles, so equal text ⇔ equal bits.
    if (!jb.contains(key) || jb[key].dump() != value.dump()) out.push_back(key);
  }
  return out;
}

}  // namespace shc::campaign
