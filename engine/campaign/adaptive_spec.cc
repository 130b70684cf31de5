#include "engine/campaign/adaptive_spec.h"

#include <algorithm>
#include <set>

#include <toml++/toml.h>

#include "engine/campaign/search_flights.h"
#include "engine/campaign/spec.h"
#include "engine/io/toml_reader.h"
#include "engine/model/state.h"

namespace shc::campaign {
namespace {

// Strict reader of one adaptive table: every key read is marked, Finish() names the others.
class TableReader {
 public:
  TableReader(const toml::table& table, const std::string& file, std::string prefix, std::vector<Diagnostic>* errors)
      : table_(table), file_(file), prefix_(std::move(prefix)), errors_(errors) {}

  Diagnostic Where(const toml::node* node, const std::string& name) const {
    const toml::source_region& src = node != nullptr ? node->source() : table_.source();
    return Diagnostic{file_, static_cast<int>(src.begin.line), static_cast<int>(src.begin.column), prefix_ + name, ""};
  }
  void Error(const toml::node* node, const std::string& name, const std::string& rule) {
    Diagnostic d = Where(node, name);
    d.rule = rule;
    errors_->push_back(d);
  }
  const toml::node* Get(const char* name) {
    seen_.insert(name);
    return table_.get(name);
  }
  void Number(const char* name, double* out, double lo, double hi) {
    const toml::node* node = Get(name);
    if (node == nullptr) return;
    std::optional<double> v;
    if (const auto* d = node->as_floating_point()) v = d->get();
    if (const auto* i = node->as_integer()) v = static_cast<double>(i->get());
    if (!v || !(*v >= lo && *v <= hi)) {
      Error(node, name, "must be a number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    } else {
      *out = *v;
    }
  }
  void Integer(const char* name, std::int64_t* out, std::int64_t lo, std::int64_t hi) {
    const toml::node* node = Get(name);
    if (node == nullptr) return;
    const auto* i = node->as_integer();
    if (i == nullptr || i->get() < lo || i->get() > hi) {
      Error(node, name, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    } else {
      *out = i->get();
    }
  }
  // A string; nullptr node when absent.
  const toml::node* String(const char* name, std::string* out) {
    const toml::node* node = Get(name);
    if (node == nullptr) return nullptr;
    const auto* s = node->as_string();
    if (s == nullptr) {
      Error(node, name, std::string("must be a string, got ") + io::TomlTypeName(*node));
      return nullptr;
    }
    *out = s->get();
    return node;
  }
  void Finish() {
    for (const auto& [key, node] : table_) {
      const std::string k(key.str());
      if (seen_.count(k) == 0) Error(&node, k, "unknown key");
    }
  }
  // An array of strings (nullptr node when absent).
  const toml::node* Strings(const char* name, std::vector<std::string>* out) {
    const toml::node* node = Get(name);
    if (node == nullptr) return nullptr;
    const toml::array* array = node->as_array();
    bool ok = array != nullptr && !array->empty();
    std::vector<std::string> values;
    if (ok) {
      for (const toml::node& e : *array) {
        if (const auto* v = e.as_string()) {
          values.push_back(v->get());
        } else {
          ok = false;
        }
      }
    }
    if (!ok) {
      Error(node, name, "must be a non-empty array of strings");
      return nullptr;
    }
    *out = values;
    return node;
  }
  // A non-empty array of numbers in [lo, hi).
  void Numbers(const char* name, std::vector<double>* out, double lo, double hi) {
    const toml::node* node = Get(name);
    if (node == nullptr) return;
    const toml::array* array = node->as_array();
    bool ok = array != nullptr && !array->empty();
    std::vector<double> values;
    if (ok) {
      for (const toml::node& e : *array) {
        std::optional<double> v;
        if (const auto* d = e.as_floating_point()) v = d->get();
        if (const auto* i = e.as_integer()) v = static_cast<double>(i->get());
        ok = ok && v && *v >= lo && *v < hi;
        if (v) values.push_back(*v);
      }
    }
    if (!ok) {
      Error(node, name, "must be a non-empty array of numbers in [" + std::to_string(lo) + ", " + std::to_string(hi) + ")");
    } else {
      *out = values;
    }
  }
  std::vector<Diagnostic>* errors() { return errors_; }

 private:
  const toml::table& table_;
  const std::string& file_;
  std::string prefix_;
  std::vector<Diagnostic>* errors_;
  std::set<std::string> seen_;
};

void ReadStopping(TableReader* r, const std::vector<Arm>& arms, StoppingSpec* out) {
  std::string text;
  if (const toml::node* node = r->String("rule", &text)) {
    Result<StoppingRule> rule = ParseStoppingRule(text, arms, r->Where(node, "rule"));
    if (rule.ok()) {
      out->rule = rule.value();
    } else {
      r->errors()->insert(r->errors()->end(), rule.errors().begin(), rule.errors().end());
    }
  } else if (r->Get("rule") == nullptr) {
    r->Error(nullptr, "rule", "missing key (required)");
  }
  r->Integer("batch_flights", &out->batch_flights, 1, 1000000);
  r->Number("confidence", &out->confidence, 0.5, 0.9999);
  r->Finish();
}

std::optional<Arm> ReadArm(TableReader* r, const char* name, const std::vector<Arm>& arms) {
  std::string text;
  const toml::node* node = r->String(name, &text);
  if (node == nullptr) return std::nullopt;
  const std::optional<Arm> arm = ArmFromName(text);
  if (!arm || std::find(arms.begin(), arms.end(), *arm) == arms.end()) {
    r->Error(node, name, "must be one of the campaign's arms (got \"" + text + "\")");
    return std::nullopt;
  }
  return arm;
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

void ReadSearchCoordinates(TableReader* r, const CampaignSpec& spec, SearchSpec* out) {
  std::vector<std::string> asked;
  const toml::node* node = r->Strings("coordinates", &asked);
  if (node == nullptr) {
    for (const char* key : kSearchCoordinates) {
      if (SearchSupport(CoordinateDispersion(spec, key))) out->coordinates.push_back(key);
    }
    if (out->mode == SearchMode::kWorstCase && out->coordinates.empty()) {
      r->Error(nullptr, "coordinates", "the spec disperses none of fault.lambda, fault.time_s, fault.bias over a "
                                       "bounded support (uniform or truncated_normal): nothing to search");
    }
    return;
  }
  for (const std::string& key : asked) {
    const bool known = std::find(std::begin(kSearchCoordinates), std::end(kSearchCoordinates), key) !=
                       std::end(kSearchCoordinates);
    if (!known) {
      r->Error(node, "coordinates", "'" + key + "' is not a search coordinate (fault.lambda, fault.time_s, fault.bias)");
    } else if (!SearchSupport(CoordinateDispersion(spec, key))) {
      r->Error(node, "coordinates", "'" + key + "' is not dispersed over a bounded support in the spec (" +
                                        ToString(CoordinateDispersion(spec, key)) +
                                        "); a search moves only uniform or truncated_normal coordinates");
    } else if (std::find(out->coordinates.begin(), out->coordinates.end(), key) == out->coordinates.end()) {
      out->coordinates.push_back(key);
    }
  }
}

void ReadSearchStrata(TableReader* r, const CampaignSpec& spec, SearchSpec* out) {
  const std::vector<std::string> allowed = ActuatorNames(spec.fault.actuator);
  std::vector<std::string> asked = allowed;
  const toml::node* node = r->Strings("actuators", &asked);
  for (const std::string& name : asked) {
    const std::optional<model::Actuator> a = model::ActuatorFromName(name);
    if (std::find(allowed.begin(), allowed.end(), name) == allowed.end() || !a ||
        static_cast<int>(*a) >= model::kNumFailableActuators) {
      r->Error(node, "actuators", "'" + name + "' is not one of the spec's fault.actuator values");
    } else {
      out->actuators.push_back(static_cast<int>(*a));
    }
  }
}

void ReadSearch(TableReader* r, const CampaignSpec& spec, SearchSpec* out) {
  out->present = true;
  std::string mode;
  const toml::node* mode_node = r->String("mode", &mode);
  if (mode_node == nullptr || (mode != "worst_case" && mode != "boundary")) {
    r->Error(mode_node, "mode", "must be \"worst_case\" or \"boundary\"");
  }
  out->mode = mode == "boundary" ? SearchMode::kBoundary : SearchMode::kWorstCase;
  out->arm = spec.arms.front();
  if (const std::optional<Arm> arm = ReadArm(r, "arm", spec.arms)) out->arm = *arm;
  out->versus = ReadArm(r, "versus", spec.arms);
  if (out->versus && *out->versus == out->arm) r->Error(r->Get("versus"), "versus", "must differ from arm");
  std::string sense = "max";
  const toml::node* sense_node = r->String("sense", &sense);
  if (sense != "max" && sense != "min") r->Error(sense_node, "sense", "must be \"max\" or \"min\"");
  out->maximise = sense != "min";
  const toml::node* objective = r->String("objective", &out->objective);
  if (out->mode == SearchMode::kWorstCase && objective == nullptr) r->Error(nullptr, "objective", "missing key (required)");
  if (objective != nullptr && !IsNumericRecordField(out->objective)) {
    r->Error(objective, "objective", "'" + out->objective + "' is not a numeric flight-record field (e.g. "
                                     "max_tracking_error_m, min_clearance_m, time_saturated_s)");
  }
  ReadSearchCoordinates(r, spec, out);
  ReadSearchStrata(r, spec, out);
  r->Integer("seeds", &out->seeds, 1, 1000);
  r->Integer("evaluations", &out->evaluations, 10, 100000);
  r->Number("global_share", &out->global_share, 0.05, 0.95);
  r->Number("x_tolerance", &out->x_tolerance, 1e-15, 0.1);
  r->Numbers("onsets_s", &out->onsets_s, 0.0, spec.duration_s);
  r->Number("lambda_tolerance", &out->lambda_tolerance, 1e-6, 0.5);
  out->arms = spec.arms;
  std::vector<std::string> arms;
  if (const toml::node* node = r->Strings("arms", &arms)) {
    out->arms.clear();
    for (const std::string& name : arms) {
      const std::optional<Arm> arm = ArmFromName(name);
      if (!arm || std::find(spec.arms.begin(), spec.arms.end(), *arm) == spec.arms.end()) {
        r->Error(node, "arms", "'" + name + "' is not one of the campaign's arms");
      } else {
        out->arms.push_back(*arm);
      }
    }
  }
  if (out->mode == SearchMode::kBoundary) {
    if (out->onsets_s.empty() && r->Get("onsets_s") == nullptr) r->Error(nullptr, "onsets_s", "missing key (required for a boundary)");
    if (!SearchSupport(spec.fault.lambda)) {
      r->Error(mode_node, "mode", "a boundary needs fault.lambda dispersed over a bounded support (uniform or "
                                  "truncated_normal): its support is the bisection's bracket");
    }
  }
  r->Finish();
}

}  // namespace

void ReadAdaptiveSections(const std::string& text, const std::string& file, CampaignSpec* spec,
                          std::vector<Diagnostic>* errors) {
  Result<toml::table> parsed = io::ParseTomlText(text, file);
  if (!parsed.ok()) return;  // ParseCampaignSpec has reported it
  const toml::table& root = parsed.value();
  if (const toml::node* node = root.get("stopping")) {
    if (const toml::table* t = node->as_table()) {
      TableReader r(*t, file, "stopping.", errors);
      ReadStopping(&r, spec->arms, &spec->adaptive.stopping);
    } else {
      TableReader top(root, file, "", errors);
      top.Error(node, "stopping", "must be a table");
    }
  }
  if (const toml::node* node = root.get("search")) {
    if (const toml::table* t = node->as_table()) {
      TableReader r(*t, file, "search.", errors);
      ReadSearch(&r, *spec, &spec->adaptive.search);
    } else {
      TableReader top(root, file, "", errors);
      top.Error(node, "search", "must be a table");
    }
  }
}

}  // namespace shc::campaign
