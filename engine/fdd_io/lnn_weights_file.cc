#include "engine/fdd_io/lnn_weights_file.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <set>

#include <nlohmann/json.hpp>

#include "engine/common/check.h"
#include "engine/common/hash.h"
#include "engine/io/atomic_file.h"
#include "engine/model/state.h"

namespace shc::fdd_io {
namespace {

using nlohmann::json;

const char* ActuatorKey(int i) { return model::ActuatorName(static_cast<model::Actuator>(i)); }

bool IsHash(const std::string& s) {
  if (s.size() != 16) return false;
  for (char c : s) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  return true;
}

// %.17g: 17 significant digits identify every double exactly (IEEE 754 binary64).
std::string Number(double v) {
  SHC_CHECK(std::isfinite(v)) << v;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string Quoted(const std::string& s) { return json(s).dump(); }

// Line and column (1-based) of byte offset `byte` in `text`.
void Position(std::string_view text, std::size_t byte, int* line, int* column) {
  *line = 1;
  *column = 1;
  for (std::size_t i = 0; i < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++*line;
      *column = 1;
    } else {
      ++*column;
    }
  }
}

class Checker {
 public:
  Checker(std::string file, std::vector<Diagnostic>* errors) : file_(std::move(file)), errors_(errors) {}

  void Error(const std::string& key, const std::string& rule) { errors_->push_back({file_, 0, 0, key, rule}); }

  // The object at `key` must be an object with exactly `keys`; returns false if not an object.
  bool Keys(const json& j, const std::string& key, const std::set<std::string>& keys) {
    if (!j.is_object()) {
      Error(key.empty() ? "(document)" : key, std::string("must be a JSON object, got ") + j.type_name());
      return false;
    }
    const std::string prefix = key.empty() ? "" : key + ".";
    for (const std::string& k : keys) {
      if (!j.contains(k)) Error(prefix + k, "missing key (required)");
    }
    for (const auto& [k, v] : j.items()) {
      if (keys.count(k) == 0) Error(prefix + k, "unknown key");
    }
    return true;
  }

  bool Double(const json& j, const std::string& key, double min, double* out) {
    if (!j.is_number()) {
      Error(key, std::string("must be a number, got ") + j.type_name());
      return false;
    }
    const double v = j.get<double>();
    if (!std::isfinite(v) || v < min) {
      Error(key, (min > -std::numeric_limits<double>::max() ? "must be finite and >= " + Number(min)
                                                            : std::string("must be finite")) +
                     " (got " + j.dump() + ")");
      return false;
    }
    *out = v;
    return true;
  }

  bool Count(const json& j, const std::string& key, int* out) {
    if (!j.is_number_integer() || j.get<long long>() < 0 ||
        j.get<long long>() > std::numeric_limits<int>::max()) {
      Error(key, "must be a non-negative integer (got " + j.dump() + ")");
      return false;
    }
    *out = static_cast<int>(j.get<long long>());
    return true;
  }

  bool Hash(const json& j, const std::string& key, std::string* out) {
    if (!j.is_string() || !IsHash(j.get<std::string>())) {
      Error(key, "must be a string of 16 lowercase hex digits (got " + j.dump() + ")");
      return false;
    }
    *out = j.get<std::string>();
    return true;
  }

 private:
  std::string file_;
  std::vector<Diagnostic>* errors_;
};

}  // namespace

std::string LnnWeightsToJson(const LnnWeightsFile& f) {
  SHC_CHECK(IsHash(f.model_hash)) << f.model_hash;
  SHC_CHECK(IsHash(f.training_spec_hash)) << f.training_spec_hash;
  std::string s = "{\n";
  s += "  \"format\": " + Quoted(kLnnWeightsFormat) + ",\n";
  s += "  \"format_version\": " + std::to_string(f.format_version) + ",\n";
  s += "  \"model_hash\": " + Quoted(f.model_hash) + ",\n";
  s += "  \"training_spec_hash\": " + Quoted(f.training_spec_hash) + ",\n";
  s += "  \"seed\": " + std::to_string(f.seed) + ",\n";
  s += "  \"engine_version\": " + Quoted(f.engine_version) + ",\n";
  s += "  \"flights\": " + std::to_string(f.flights) + ",\n";
  s += "  \"lost_flights\": " + std::to_string(f.lost_flights) + ",\n";
  s += "  \"actuators\": {\n";
  for (int i = 0; i < fdd::kFailable; ++i) {
    const fdd::LinearNeuron& n = f.weights.neuron[i];
    const fdd::LnnActuatorReport& r = f.report[i];
    s += std::string("    \"") + ActuatorKey(i) + "\": {\n";
    s += "      \"W\": [";
    for (int k = 0; k < fdd::kLnnInputs; ++k) s += (k > 0 ? ", " : "") + Number(n.W(k));
    s += "],\n";
    s += "      \"b\": " + Number(n.b) + ",\n";
    s += "      \"train_rmse\": " + Number(r.train_rmse) + ",\n";
    s += "      \"validation_rmse\": " + Number(r.validation_rmse) + ",\n";
    s += "      \"train_samples\": " + std::to_string(r.train_samples) + ",\n";
    s += "      \"validation_samples\": " + std::to_string(r.validation_samples) + "\n";
    s += std::string("    }") + (i + 1 < fdd::kFailable ? "," : "") + "\n";
  }
  s += "  }\n}\n";
  return s;
}

std::string LnnWeightsHash(const LnnWeightsFile& file) { return HexHash(LnnWeightsToJson(file)); }

Result<LnnWeightsFile> ParseLnnWeights(std::string_view text, const std::string& file_name) {
  std::vector<Diagnostic> errors;
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    Diagnostic d{file_name, 0, 0, "", std::string("JSON syntax error: ") + e.what()};
    Position(text, e.byte > 0 ? e.byte - 1 : 0, &d.line, &d.column);
    return std::vector<Diagnostic>{d};
  }
  Checker check(file_name, &errors);
  LnnWeightsFile f;
  if (!check.Keys(j, "", {"format", "format_version", "model_hash", "training_spec_hash", "seed",
                          "engine_version", "flights", "lost_flights", "actuators"})) {
    return errors;
  }
  if (j.contains("format") && j["format"] != kLnnWeightsFormat) {
    check.Error("format", std::string("must be \"") + kLnnWeightsFormat + "\" (got " + j["format"].dump() + ")");
  }
  if (j.contains("format_version")) {
    const json& v = j["format_version"];
    if (!v.is_number_integer() || v.get<long long>() != kLnnWeightsFormatVersion) {
      check.Error("format_version", "unsupported format version " + v.dump() + " (this shc reads version " +
                                        std::to_string(kLnnWeightsFormatVersion) + ")");
    }
  }
  if (j.contains("model_hash")) check.Hash(j["model_hash"], "model_hash", &f.model_hash);
  if (j.contains("training_spec_hash")) {
    check.Hash(j["training_spec_hash"], "training_spec_hash", &f.training_spec_hash);
  }
  if (j.contains("seed")) {
    if (j["seed"].is_number_unsigned()) {
      f.seed = j["seed"].get<std::uint64_t>();
    } else {
      check.Error("seed", "must be a non-negative integer (got " + j["seed"].dump() + ")");
    }
  }
  if (j.contains("engine_version")) {
    if (j["engine_version"].is_string() && !j["engine_version"].get<std::string>().empty()) {
      f.engine_version = j["engine_version"].get<std::string>();
    } else {
      check.Error("engine_version", "must be a non-empty string (got " + j["engine_version"].dump() + ")");
    }
  }
  if (j.contains("flights")) check.Count(j["flights"], "flights", &f.flights);
  if (j.contains("lost_flights")) check.Count(j["lost_flights"], "lost_flights", &f.lost_flights);
  if (j.contains("actuators")) {
    std::set<std::string> names;
    for (int i = 0; i < fdd::kFailable; ++i) names.insert(ActuatorKey(i));
    const json& a = j["actuators"];
    if (check.Keys(a, "actuators", names)) {
      for (int i = 0; i < fdd::kFailable; ++i) {
        const std::string key = std::string("actuators.") + ActuatorKey(i);
        if (!a.contains(ActuatorKey(i))) continue;
        const json& n = a[ActuatorKey(i)];
        if (!check.Keys(n, key, {"W", "b", "train_rmse", "validation_rmse", "train_samples",
                                 "validation_samples"})) {
          continue;
        }
        fdd::LinearNeuron& neuron = f.weights.neuron[i];
        fdd::LnnActuatorReport& report = f.report[i];
        if (n.contains("W")) {
          const json& w = n["W"];
          if (!w.is_array() || w.size() != static_cast<std::size_t>(fdd::kLnnInputs)) {
            check.Error(key + ".W", "must be an array of exactly " + std::to_string(fdd::kLnnInputs) +
                                        " numbers (got " +
                                        (w.is_array() ? std::to_string(w.size()) + " entries" : w.type_name()) + ")");
          } else {
            for (int k = 0; k < fdd::kLnnInputs; ++k) {
              check.Double(w[k], key + ".W[" + std::to_string(k) + "]", -std::numeric_limits<double>::max(),
                           &neuron.W(k));
            }
          }
        }
        if (n.contains("b")) check.Double(n["b"], key + ".b", -std::numeric_limits<double>::max(), &neuron.b);
        if (n.contains("train_rmse")) check.Double(n["train_rmse"], key + ".train_rmse", 0.0, &report.train_rmse);
        if (n.contains("validation_rmse")) {
          check.Double(n["validation_rmse"], key + ".validation_rmse", 0.0, &report.validation_rmse);
        }
        if (n.contains("train_samples")) check.Count(n["train_samples"], key + ".train_samples", &report.train_samples);
        if (n.contains("validation_samples")) {
          check.Count(n["validation_samples"], key + ".validation_samples", &report.validation_samples);
        }
      }
    }
  }
  if (!errors.empty()) return errors;
  return f;
}

Result<LnnWeightsFile> LoadLnnWeightsFile(const std::string& path, const std::string& expected_model_hash) {
  std::string text, error;
  if (!io::ReadFile(path, &text, &error)) return std::vector<Diagnostic>{{path, 0, 0, "", "cannot open file"}};
  Result<LnnWeightsFile> r = ParseLnnWeights(text, path);
  if (!r.ok()) return r;
  if (!expected_model_hash.empty() && r.value().model_hash != expected_model_hash) {
    return std::vector<Diagnostic>{{path, 0, 0, "model_hash",
                                    "weights were trained for model " + r.value().model_hash +
                                        ", this model is " + expected_model_hash}};
  }
  return r;
}

}  // namespace shc::fdd_io
