#pragma once
/// @file
/// Statistical gates for `shc report --require FILE` (docs/REPORT.md §Gates). A gate file is TOML
/// with exactly one key, an array of gate strings:
///
///     gates = [
///       "lower95(p_detect) >= 0.99",
///       "upper95(p_false_alarm) <= 0.01",
///       "p(outcome.reached_goal, arm=shc) >= 0.9",
///     ]
///
/// Grammar of one gate (whitespace between tokens is free):
///     gate      := statistic "(" metric { "," option } ")" comparator number
///     statistic := p | lower95 | upper95 | k | n          (proportions)
///                | rate | lower95 | upper95 | count       (false_alarm_per_hour)
///                | median | p95 | max | mean | wilks95 | n (distributions)
///     option    := "arm" "=" NAME | "method" "=" ("wilson" | "clopper_pearson")
///     comparator:= ">=" | "<=" | ">" | "<"
/// lower95/upper95 are the ends of the two-sided 95 % interval printed in the report: Wilson by
/// default, Clopper–Pearson with method=clopper_pearson, Garwood for the rate. Without `arm` the
/// gate must hold in every arm. A value that is not measured (n = 0) fails its gate.

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/common/result.h"

namespace shc::report {

/// One parsed gate.
struct Gate {
  std::string text;       ///< as written
  std::string file;       ///< gate file
  int line = 0;           ///< 1-based line of the string in the file
  int column = 0;
  std::string statistic;  ///< p, lower95, ...
  std::string metric;     ///< p_detect, outcome.reached_goal, detection_delay_s, ...
  std::optional<std::string> arm;
  std::string method = "wilson";  ///< wilson | clopper_pearson
  std::string comparator;         ///< >=, <=, >, <
  double threshold = 0.0;

  /// "file:line".
  std::string Location() const;
};

/// Metric names a gate accepts (docs/REPORT.md lists their meaning).
std::vector<std::string> GateMetricNames();

/// Parses one gate string; errors carry `file`, `line`, `column` and the key "gates[index]".
Result<Gate> ParseGate(const std::string& text, const std::string& file, int line, int column, int index);

/// Parses the TOML text of a gate file strictly (only `gates`, a non-empty array of strings, every
/// string a valid gate); all errors at once, each naming file:line and the rule.
Result<std::vector<Gate>> ParseGateFile(const std::string& toml_text, const std::string& file);

/// Reads and parses `path`.
Result<std::vector<Gate>> LoadGates(const std::string& path);

/// Evaluates the gates on a report document (report.h) and returns the `gates` member of the
/// document: {file, passed, results: [{gate, location, campaign, arm, value, passed, note}]}.
/// A gate naming an arm that no campaign has is an input error (naming file:line).
Result<nlohmann::json> EvaluateGates(const std::vector<Gate>& gates, const nlohmann::json& report,
                                     const std::string& file);

}  // namespace shc::report
