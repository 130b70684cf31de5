#include "engine/campaign/adaptive_spec.h"

#include <algorithm>

#include <toml++/toml.h>

#include "engine/campaign/search_flights.h"
#include "engine/campaign/spec.h"
#include "engine/common/range.h"
#include "engine/io/toml_reader.h"
#include "engine/model/actuators.h"
#include "engine/model/state.h"

namespace shc::campaign {
namespace {

std::vector<std::string> ArmNames(const CampaignSpec& spec) {
  std::vector<std::string> names;
  for (const ArmDefinition& a : spec.arms) names.push_back(a.name);
  return names;
}

bool Contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

// The actuator names a spec's fault.actuator can take.
std::vector<std::string> ActuatorNames(const Dispersion& d) {
  std::vector<std::string> names;
  if (const auto* c = std::get_if<Choice>(&d)) {
    for (const ChoiceValue& v : c->values) {
      if (const auto* s = std::get_if<std::string>(&v)) names.push_back(*s);
    }
  }
  return names;
}

void CheckArm(io::StrictTomlReader* r, const char* key, const std::vector<std::string>& arms, std::string* arm) {
  if (arm->empty()) return;
  if (!Contains(arms, *arm)) {
    r->Error(r->table().get(key), key, "must be one of the campaign's arms " + io::JoinNames(arms) + " (got \"" + *arm + "\")");
  }
}

void CheckCoordinates(io::StrictTomlReader* r, const CampaignSpec& spec, SearchSpec* s) {
  const toml::node* node = r->table().get("coordinates");
  if (node == nullptr) {
    for (const char* key : kSearchCoordinates) {
      if (SearchSupport(CoordinateDispersion(spec, key))) s->coordinates.push_back(key);
    }
    if (s->mode == SearchMode::kWorstCase && s->coordinates.empty()) {
      r->Error(nullptr, "coordinates", "the spec disperses none of fault.lambda, fault.time_s, fault.bias over a "
                                       "bounded support (uniform or truncated_normal): nothing to search");
    }
    return;
  }
  std::vector<std::string> ordered;
  for (const char* key : kSearchCoordinates) {  // kSearchCoordinates order, each once
    if (Contains(s->coordinates, key)) ordered.push_back(key);
  }
  for (const std::string& key : s->coordinates) {
    if (std::find(std::begin(kSearchCoordinates), std::end(kSearchCoordinates), key) == std::end(kSearchCoordinates)) {
      r->Error(node, "coordinates", "'" + key + "' is not a search coordinate (fault.lambda, fault.time_s, fault.bias)");
    } else if (!SearchSupport(CoordinateDispersion(spec, key))) {
      r->Error(node, "coordinates", "'" + key + "' is not dispersed over a bounded support in the spec (" +
                                        ToString(CoordinateDispersion(spec, key)) +
                                        "); a search moves only uniform or truncated_normal coordinates");
    }
  }
  s->coordinates = ordered;
}

void CheckStrata(io::StrictTomlReader* r, const CampaignSpec& spec, SearchSpec* s) {
  const std::vector<std::string> allowed = ActuatorNames(spec.fault.actuator);
  const std::vector<std::string> asked = s->actuator_names.empty() ? allowed : s->actuator_names;
  for (const std::string& name : asked) {
    const std::optional<model::Actuator> a = model::ActuatorFromName(name);
    if (!Contains(allowed, name) || !a || static_cast<int>(*a) >= model::kNumFailableActuators) {
      r->Error(r->table().get("actuators"), "actuators",
               "'" + name + "' is not one of the spec's fault.actuator values " + io::JoinNames(allowed));
    } else if (std::find(s->actuators.begin(), s->actuators.end(), static_cast<int>(*a)) == s->actuators.end()) {
      s->actuators.push_back(static_cast<int>(*a));
    }
  }
}

}  // namespace

void CheckStoppingTable(io::StrictTomlReader* r, CampaignSpec* spec) {
  const toml::node* node = r->table().get("rule");
  // An absent or empty rule, or no arm (a broken campaign.arms), is reported by the reader.
  if (node == nullptr || spec->adaptive.stopping_rule_text.empty() || spec->arms.empty()) return;
  Diagnostic where;
  Result<StoppingRule> rule = ParseStoppingRule(spec->adaptive.stopping_rule_text, ArmNames(*spec), where);
  if (rule.ok()) {
    spec->adaptive.stopping.rule = rule.value();
  } else {
    for (const Diagnostic& d : rule.errors()) r->Error(node, "rule", d.rule);
  }
}

void CheckSearchTable(io::StrictTomlReader* r, CampaignSpec* spec) {
  SearchSpec& s = spec->adaptive.search;
  s.present = true;
  const std::vector<std::string> arms = ArmNames(*spec);
  if (arms.empty()) return;  // campaign.arms is broken: reported there
  CheckArm(r, "arm", arms, &s.arm);
  CheckArm(r, "versus", arms, &s.versus);
  if (s.arm.empty()) s.arm = arms.front();
  if (!s.versus.empty() && s.versus == s.arm) r->Error(r->table().get("versus"), "versus", "must differ from arm");
  const toml::node* objective = r->table().get("objective");
  if (s.mode == SearchMode::kWorstCase && objective == nullptr) {
    r->Error(nullptr, "objective", "missing key (required for mode = \"worst_case\")");
  }
  if (objective != nullptr && !IsNumericRecordField(s.objective)) {
    r->Error(objective, "objective", "'" + s.objective + "' is not a numeric flight-record field (e.g. "
                                     "max_tracking_error_m, min_clearance_m, time_saturated_s)");
  }
  CheckCoordinates(r, *spec, &s);
  CheckStrata(r, *spec, &s);
  for (double t : s.onsets_s) {
    if (!(t < spec->duration_s)) {
      r->Error(r->table().get("onsets_s"), "onsets_s",
               "onset " + FormatNumber(t) + " s must be before the flight's end (campaign.duration_s = " +
                   FormatNumber(spec->duration_s) + ")");
    }
  }
  const toml::node* arms_node = r->table().get("arms");
  for (const std::string& name : s.arms) {
    if (!Contains(arms, name)) {
      r->Error(arms_node, "arms", "'" + name + "' is not one of the campaign's arms " + io::JoinNames(arms));
    }
  }
  if (s.arms.empty()) s.arms = arms;
  if (s.mode == SearchMode::kBoundary) {
    if (r->table().get("onsets_s") == nullptr) {
      r->Error(nullptr, "onsets_s", "missing key (required for mode = \"boundary\")");
    }
    if (!SearchSupport(spec->fault.lambda)) {
      r->Error(r->table().get("mode"), "mode",
               "a boundary needs fault.lambda dispersed over a bounded support (uniform or truncated_normal): its "
               "support is the bisection's bracket");
    }
  }
}

}  // namespace shc::campaign
