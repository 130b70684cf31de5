#include "engine/campaign/safety_spec.h"

#include <optional>

#include <nlohmann/json.hpp>

#include "engine/io/toml_reader.h"

namespace shc::campaign {
namespace {

constexpr double kMaxDistanceM = 1000.0;   // the scene extent's order of magnitude
constexpr double kMaxTimeS = 86400.0;      // a day: longer than any flight

// Calls f(key, member, range) for every [safety] key, in the order of safety_spec.h.
template <class L, class F>
void ForEachLimit(L& l, F&& f) {
  f("goal_tolerance_m", l.goal_tolerance_m, model::Range{0.0, kMaxDistanceM, true});
  f("deadline_s", l.deadline_s, model::Range{0.0, kMaxTimeS, true});
  f("corridor_half_width_m", l.corridor_half_width_m, model::Range{0.0, kMaxDistanceM, true});
  f("max_attitude_rad", l.max_attitude_rad, model::Range{0.0, 3.2, true});
  f("min_rotor_speed_fraction", l.min_rotor_speed_fraction, model::Range::Closed(0.0, 1.0));
  f("saturation_window_s", l.saturation_window_s, model::Range{0.0, kMaxTimeS, true});
  f("recovery_tolerance_m", l.recovery_tolerance_m, model::Range{0.0, kMaxDistanceM, true});
  f("hold_time_s", l.hold_time_s, model::Range::Closed(0.0, kMaxTimeS));
}

}  // namespace

void ReadSafetySection(const toml::table& table, const std::string& file, std::vector<Diagnostic>* errors,
                       SafetyLimits* limits) {
  io::StrictTomlReader reader(table, file, "safety.", errors, /*allow_missing=*/true);
  ForEachLimit(*limits, [&](const char* key, std::optional<double>& member, model::Range range) {
    const bool present = table.get(key) != nullptr;
    double value = 0.0;
    const std::size_t before = errors->size();
    reader.Field(key, &value, range);
    if (present && errors->size() == before) member = value;
  });
  reader.ReportUnknownKeys();
}

nlohmann::json SafetyJson(const SafetyLimits& limits) {
  nlohmann::json out = nlohmann::json::object();
  ForEachLimit(limits, [&](const char* key, const std::optional<double>& member, model::Range) {
    if (member) out[key] = *member;
  });
  return out;
}

bool AnySafetyLimit(const SafetyLimits& limits) { return !SafetyJson(limits).empty(); }

}  // namespace shc::campaign
