#include "analysis/report/gates.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <set>

#include <toml++/toml.h>

#include "engine/io/toml_reader.h"


namespace shc::report {
namespace {

using nlohmann::json;

enum class MetricKind { kProportion, kRate, kDistribution };

constexpr const char* kProportionMetrics[] = {
    "p_detect",      "p_missed",        "p_false_alarm",         "p_isolation",
    "p_isolation_given_detected", "p_wrong_isolation", "p_safe_given_detected",
    "p_safe_given_missed", "p_safe_fault_free"};
constexpr const char* kOutcomes[] = {"reached_goal", "collision", "lost_control", "saturated_unrecovered",
                                     "timeout", "infeasible_synthesis", "error"};
constexpr const char* kDistributionMetrics[] = {"detection_delay_s", "lambda_error_abs", "bias_error_abs"};

std::optional<MetricKind> Classify(const std::string& metric) {
  for (const char* m : kProportionMetrics) {
    if (metric == m) return MetricKind::kProportion;
  }
  for (const char* o : kOutcomes) {
    if (metric == std::string("outcome.") + o) return MetricKind::kProportion;
  }
  if (metric == "false_alarm_per_hour") return MetricKind::kRate;
  for (const char* m : kDistributionMetrics) {
    if (metric == m) return MetricKind::kDistribution;
  }
  return std::nullopt;
}

const std::set<std::string>& Statistics(MetricKind kind) {
  static const std::set<std::string> kProportion = {"p", "lower95", "upper95", "k", "n"};
  static const std::set<std::string> kRate = {"rate", "lower95", "upper95", "count"};
  static const std::set<std::string> kDistribution = {"median", "p95", "max", "mean", "wilks95", "n"};
  switch (kind) {
    case MetricKind::kProportion: return kProportion;
    case MetricKind::kRate: return kRate;
    case MetricKind::kDistribution: return kDistribution;
  }
  return kProportion;
}

std::string Join(const std::set<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

// A minimal cursor over one gate string.
class Cursor {
 public:
  explicit Cursor(const std::string& s) : s_(s) {}
  void SkipSpace() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  bool AtEnd() {
    SkipSpace();
    return i_ >= s_.size();
  }
  bool Accept(const std::string& token) {
    SkipSpace();
    if (s_.compare(i_, token.size(), token) == 0) {
      i_ += token.size();
      return true;
    }
    return false;
  }
  std::string Name() {
    SkipSpace();
    const std::size_t start = i_;
    while (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '_' || s_[i_] == '.')) ++i_;
    return s_.substr(start, i_ - start);
  }
  std::string Rest() {
    SkipSpace();
    return s_.substr(i_);
  }
  std::size_t position() const { return i_; }

 private:
  const std::string& s_;
  std::size_t i_ = 0;
};

const char* kGrammar =
    "expected statistic(metric[, arm=NAME][, method=wilson|clopper_pearson]) >=|<=|>|< number";

}  // namespace

std::string Gate::Location() const { return file + ":" + std::to_string(line); }

std::vector<std::string> GateMetricNames() {
  std::vector<std::string> names(std::begin(kProportionMetrics), std::end(kProportionMetrics));
  for (const char* o : kOutcomes) names.push_back(std::string("outcome.") + o);
  names.push_back("false_alarm_per_hour");
  names.insert(names.end(), std::begin(kDistributionMetrics), std::end(kDistributionMetrics));
  return names;
}

Result<Gate> ParseGate(const std::string& text, const std::string& file, int line, int column, int index) {
  const std::string key = "gates[" + std::to_string(index) + "]";
  auto fail = [&](const std::string& rule) -> Result<Gate> {
    return std::vector<Diagnostic>{Diagnostic{file, line, column, key, "'" + text + "': " + rule}};
  };
  Gate g;
  g.text = text;
  g.file = file;
  g.line = line;
  g.column = column;
  Cursor c(text);
  g.statistic = c.Name();
  if (g.statistic.empty() || !c.Accept("(")) return fail(kGrammar);
  g.metric = c.Name();
  const std::optional<MetricKind> kind = Classify(g.metric);
  if (!kind) {
    std::string names;
    for (const std::string& n : GateMetricNames()) names += (names.empty() ? "" : ", ") + n;
    return fail("unknown metric '" + g.metric + "' (known: " + names + ")");
  }
  if (Statistics(*kind).count(g.statistic) == 0) {
    return fail("statistic '" + g.statistic + "' does not apply to " + g.metric + " (use one of " +
                Join(Statistics(*kind)) + ")");
  }
  bool have_arm = false, have_method = false;
  while (c.Accept(",")) {
    const std::string option = c.Name();
    if (!c.Accept("=")) return fail("option '" + option + "' needs '=' and a value; " + kGrammar);
    const std::string value = c.Name();
    if (value.empty()) return fail("option '" + option + "' has no value");
    if (option == "arm" && !have_arm) {
      g.arm = value;
      have_arm = true;
    } else if (option == "method" && !have_method) {
      if (value != "wilson" && value != "clopper_pearson") {
        return fail("method must be wilson or clopper_pearson (got '" + value + "')");
      }
      if (*kind != MetricKind::kProportion || (g.statistic != "lower95" && g.statistic != "upper95")) {
        return fail("method applies only to lower95/upper95 of a proportion");
      }
      g.method = value;
      have_method = true;
    } else {
      return fail("unknown or repeated option '" + option + "' (options: arm=NAME, method=wilson|clopper_pearson)");
    }
  }
  if (!c.Accept(")")) return fail(kGrammar);
  for (const char* op : {">=", "<=", ">", "<"}) {
    if (c.Accept(op)) {
      g.comparator = op;
      break;
    }
  }
  if (g.comparator.empty()) return fail("missing comparator (>=, <=, > or <); " + std::string(kGrammar));
  const std::string number = c.Rest();
  char* end = nullptr;
  g.threshold = std::strtod(number.c_str(), &end);
  if (number.empty() || end != number.c_str() + number.size() || !std::isfinite(g.threshold)) {
    return fail("threshold must be a finite number (got '" + number + "')");
  }
  return g;
}

Result<std::vector<Gate>> ParseGateFile(const std::string& toml_text, const std::string& file) {
  Result<toml::table> parsed = io::ParseTomlText(toml_text, file);  // size and depth limits first
  if (!parsed.ok()) return parsed.errors();
  const toml::table& table = parsed.value();
  std::vector<Diagnostic> errors;
  for (const auto& [k, node] : table) {
    if (k.str() != "gates") {
      errors.push_back(Diagnostic{file, static_cast<int>(node.source().begin.line),
                                  static_cast<int>(node.source().begin.column), std::string(k.str()),
                                  "unknown key (a gate file has only 'gates', an array of strings)"});
    }
  }
  std::vector<Gate> gates;
  const toml::node* node = table.get("gates");
  if (node == nullptr) {
    errors.push_back(Diagnostic{file, 1, 0, "gates", "missing: a gate file needs gates = [\"...\", ...]"});
  } else if (const toml::array* array = node->as_array(); array == nullptr) {
    errors.push_back(Diagnostic{file, static_cast<int>(node->source().begin.line),
                                static_cast<int>(node->source().begin.column), "gates",
                                "must be an array of gate strings"});
  } else if (array->empty()) {
    errors.push_back(Diagnostic{file, static_cast<int>(node->source().begin.line),
                                static_cast<int>(node->source().begin.column), "gates",
                                "must list at least one gate"});
  } else {
    int index = 0;
    for (const toml::node& element : *array) {
      const int line = static_cast<int>(element.source().begin.line);
      const int column = static_cast<int>(element.source().begin.column);
      if (const auto* s = element.as_string()) {
        Result<Gate> g = ParseGate(s->get(), file, line, column, index);
        if (g.ok()) {
          gates.push_back(g.value());
        } else {
          errors.insert(errors.end(), g.errors().begin(), g.errors().end());
        }
      } else {
        errors.push_back(Diagnostic{file, line, column, "gates[" + std::to_string(index) + "]",
                                    "must be a string such as \"lower95(p_detect) >= 0.99\""});
      }
      ++index;
    }
  }
  if (!errors.empty()) return errors;
  return gates;
}

Result<std::vector<Gate>> LoadGates(const std::string& path) {
  Result<std::string> text = io::ReadTomlFile(path);  // regular file, size limit before reading
  if (!text.ok()) return text.errors();
  return ParseGateFile(text.value(), path);
}

namespace {

// The JSON object of the gate's metric in one arm.
const json& MetricNode(const json& arm, const std::string& metric) {
  if (metric.rfind("outcome.", 0) == 0) return arm["outcomes"][metric.substr(8)];
  if (metric == "lambda_error_abs") return arm["lambda_error"]["abs"];
  if (metric == "bias_error_abs") return arm["bias_error"]["abs"];
  return arm[metric];
}

json GateValue(const Gate& g, const json& node) {
  const MetricKind kind = *Classify(g.metric);
  const std::string& s = g.statistic;
  if (kind == MetricKind::kProportion) {
    if (s == "p") return node["p"];
    if (s == "k" || s == "n") return node[s];
    const json& interval = node[g.method == "wilson" ? "wilson_95" : "clopper_pearson_95"];
    return interval.is_null() ? json(nullptr) : interval[s == "lower95" ? 0 : 1];
  }
  if (kind == MetricKind::kRate) {
    if (s == "rate") return node["per_hour"];
    if (s == "count") return node["count"];
    // No exposure: not measured even though a count of 0 exists.
    const json& interval = node["garwood_95"];
    return interval.is_null() ? json(nullptr) : interval[s == "lower95" ? 0 : 1];
  }
  if (s == "wilks95") return node["wilks_95_95"].is_null() ? json(nullptr) : node["wilks_95_95"]["value"];
  return node[s];
}

bool Compare(double value, const std::string& op, double threshold) {
  if (op == ">=") return value >= threshold;
  if (op == "<=") return value <= threshold;
  if (op == ">") return value > threshold;
  return value < threshold;
}

}  // namespace

Result<json> EvaluateGates(const std::vector<Gate>& gates, const json& report, const std::string& file) {
  std::vector<Diagnostic> errors;
  json results = json::array();
  bool passed = true;
  for (const Gate& g : gates) {
    bool arm_found = !g.arm.has_value();
    std::string known;
    for (const json& c : report["campaigns"]) {
      for (const json& a : c["arms"]) {
        const std::string name = a["name"].get<std::string>();
        known += (known.empty() ? "" : ", ") + name;
        if (g.arm && *g.arm != name) continue;
        arm_found = true;
        const json value = GateValue(g, MetricNode(a, g.metric));
        json r;
        r["gate"] = g.text;
        r["location"] = g.Location();
        r["campaign"] = c["name"];
        r["arm"] = name;
        r["value"] = value;
        if (value.is_null()) {
          r["passed"] = false;
          r["note"] = "not measured (no data): a gate needs a measured value";
        } else {
          r["passed"] = Compare(value.get<double>(), g.comparator, g.threshold);
          r["note"] = "";
        }
        passed = passed && r["passed"].get<bool>();
        results.push_back(r);
      }
    }
    if (!arm_found) {
      errors.push_back(Diagnostic{g.file, g.line, g.column, "arm",
                                  "'" + g.text + "': the database has no arm '" + *g.arm + "' (arms: " + known + ")"});
    } else if (!g.arm && results.empty()) {
      errors.push_back(Diagnostic{g.file, g.line, g.column, "", "'" + g.text + "': the database has no arm"});
    }
  }
  if (!errors.empty()) return errors;
  return json{{"file", file}, {"passed", passed}, {"results", results}};
}

}  // namespace shc::report
