#include "engine/campaign/record_json.h"

#include <cmath>
#include <limits>
#include <optional>
#include <set>
#include <type_traits>

#include "engine/model/state.h"

namespace shc::campaign {
namespace {

using Json = nlohmann::json;


// JSON has no NaN or infinity: a non-finite number is written as its name (a string), so it is
// never confused with null (absent).
Json Number(double v) {
  if (std::isfinite(v)) return v;
  return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
}

Json ActuatorJson(int actuator) {
  if (actuator >= -1 && actuator < model::kNumActuators) return model::ActuatorIndexName(actuator);
  return actuator;  // not an actuator: shown as it is rather than hidden behind a name
}

struct ToJson {
  Json j;
  bool include_cost;

  template <class T>
  static Json Value(const T& v) {
    if constexpr (std::is_same_v<T, double>) return Number(v);
    else if constexpr (std::is_same_v<T, FlightOutcome>) return FlightOutcomeName(v);
    else return v;
  }
  template <class T>
  static Json Value(const std::optional<T>& v) {
    return v ? Value(*v) : Json();
  }
  template <class T>
  void Field(const char* name, const T* v, const FieldInfo& info) {
    if (!info.hashed && !include_cost) return;
    if constexpr (std::is_same_v<T, int>) {
      if (info.form == FieldForm::kActuator) {
        j[name] = ActuatorJson(*v);
        return;
      }
    }
    if constexpr (std::is_same_v<T, std::string>) {
      if (info.form == FieldForm::kJsonText) {
        Json parsed = Json::parse(*v, nullptr, /*allow_exceptions=*/false);
        j[name] = parsed.is_discarded() ? Json(*v) : std::move(parsed);
        return;
      }
    }
    j[name] = Value(*v);
  }
};

struct FromJson {
  const Json& j;
  std::string file;
  std::vector<Diagnostic> errors;
  std::set<std::string> seen;

  void Error(const std::string& key, const std::string& rule) { errors.push_back(Diagnostic{file, 0, 0, key, rule}); }

  // Each returns false if `v` has the wrong type for the field.
  static bool Read(const Json& v, double* out) {
    if (v.is_number()) *out = v.get<double>();
    else if (v == "nan") *out = std::numeric_limits<double>::quiet_NaN();
    else if (v == "inf") *out = std::numeric_limits<double>::infinity();
    else if (v == "-inf") *out = -std::numeric_limits<double>::infinity();
    else return false;
    return true;
  }
  static bool Read(const Json& v, bool* out) {
    if (!v.is_boolean()) return false;
    *out = v.get<bool>();
    return true;
  }
  static bool Read(const Json& v, std::string* out) {
    if (!v.is_string()) return false;
    *out = v.get<std::string>();
    return true;
  }
  static bool Read(const Json& v, FlightOutcome* out) {
    const std::optional<FlightOutcome> o = v.is_string() ? FlightOutcomeFromName(v.get<std::string>()) : std::nullopt;
    if (o) *out = *o;
    return o.has_value();
  }
  template <class T>
  static bool Read(const Json& v, T* out) {
    static_assert(std::is_integral_v<T>);
    if (!v.is_number_integer()) return false;
    *out = v.get<T>();
    return true;
  }
  template <class T>
  static bool Read(const Json& v, std::optional<T>* out) {
    if (v.is_null()) {
      out->reset();
      return true;
    }
    T value{};
    if (!Read(v, &value)) return false;
    *out = value;
    return true;
  }
  static bool ReadActuator(const Json& v, int* out) {
    if (v.is_number_integer()) {
      *out = v.get<int>();
      return true;
    }
    if (!v.is_string()) return false;
    if (v == model::ActuatorIndexName(-1)) {
      *out = -1;
      return true;
    }
    const std::optional<model::Actuator> a = model::ActuatorFromName(v.get<std::string>());
    if (a) *out = static_cast<int>(*a);
    return a.has_value();
  }

  template <class T>
  void Field(const char* name, T* out, const FieldInfo& info) {
    seen.insert(name);
    if (!j.contains(name)) {
      if (info.hashed) Error(name, "is missing");
      return;
    }
    const Json& v = j.at(name);
    if constexpr (std::is_same_v<T, int>) {
      if (info.form == FieldForm::kActuator) {
        if (!ReadActuator(v, out)) Error(name, "must be an actuator name (left, right, back, tail, none)");
        return;
      }
    }
    if constexpr (std::is_same_v<T, std::string>) {
      if (info.form == FieldForm::kJsonText) {
        *out = v.is_string() ? v.get<std::string>() : v.dump();
        return;
      }
    }
    if (!Read(v, out)) Error(name, "has the wrong type or an unknown name (got " + v.dump() + ")");
  }
};

}  // namespace

Json FlightRecordToJson(const FlightRecord& r, bool include_cost) {
  ToJson visitor{Json::object(), include_cost};
  r.Visit(&visitor);
  return std::move(visitor.j);
}

Result<FlightRecord> FlightRecordFromJson(const Json& json, const std::string& file) {
  if (!json.is_object()) {
    return std::vector<Diagnostic>{Diagnostic{file, 0, 0, "", "a flight record must be a JSON object"}};
  }
  FlightRecord r;
  FromJson visitor{json, file, {}, {}};
  r.Visit(&visitor);
  for (const auto& [key, value] : json.items()) {
    if (visitor.seen.count(key) == 0) visitor.Error(key, "is not a field of a flight record");
  }
  if (!visitor.errors.empty()) return visitor.errors;
  return r;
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
