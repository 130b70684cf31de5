#pragma once
/// @file
/// The statistical report of a results database (docs/design.md §7, docs/REPORT.md): per
/// campaign and per arm, every proportion as {k, n, p, wilson_95, clopper_pearson_95} (both
/// two-sided 95 %), event rates per flight hour with the Garwood interval, distributions with
/// Wilks bounds, the detection-deadline table, the recoverability map, stratified tables, paired
/// arm comparisons (exact McNemar), convergence curves and the WSSR ROC.
///
/// The report is a JSON document whose shape schemas/report.schema.json describes; the Markdown and
/// HTML renderers and the gates read that same document, so every format prints the same numbers.
/// A value with no data (n = 0) is JSON null ("not measured"), never 0.
///
/// Thread-safety: BuildReport is reentrant (no global state).

#include <string>

#include <nlohmann/json.hpp>

#include "analysis/report/database.h"
#include "engine/common/result.h"

namespace shc::report {

/// Version of the report document (`report_version`), bumped with schemas/report.schema.json.
inline constexpr int kReportVersion = 1;
/// Confidence level of every interval in the report.
inline constexpr double kConfidence = 0.95;
/// Most points of an ROC curve kept in the document (evenly thinned, the last one always kept);
/// the AUC is computed from every point.
inline constexpr std::size_t kMaxRocPoints = 200;

/// Bin edges of the stratified tables and maps (docs/REPORT.md §Bins).
/// λ (remaining effectiveness) bins: [0, .25), [.25, .5), [.5, .75), [.75, 1]; low λ = severe.
inline constexpr double kLambdaEdges[] = {0.0, 0.25, 0.5, 0.75, 1.0};
/// Fault-time bins: this many equal-width bins over the campaign's observed onset range.
inline constexpr int kFaultTimeBins = 4;
/// World strata (docs/world.md): steady wind speed bins [m/s] and turbulence-intensity bins by
/// W20 [m/s] (0 = none; 7.7 light, 15.4 moderate, 23.2 severe); the last bin of each is open.
inline constexpr double kWindSpeedEdges[] = {0.0, 2.0, 4.0, 6.0, 8.0};
inline constexpr double kW20Edges[] = {0.0, 1e-9, 7.7, 15.4, 23.2};
/// Detection-delay bins [s] of the deadline table (the last is open-ended).
inline constexpr double kDelayEdges[] = {0.0, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0};

/// The report document computed from `contents` (see ReadDatabase).
nlohmann::json ComputeReport(const DatabaseContents& contents);

/// ReadDatabase + ComputeReport. Errors name the file.
Result<nlohmann::json> BuildReport(const std::string& database_path);

/// {k, n, p, wilson_95, clopper_pearson_95} (+ zero_failure_upper_95 when k = 0 < n); p and the
/// intervals are null when n = 0.
nlohmann::json ProportionJson(std::uint64_t k, std::uint64_t n);

}  // namespace shc::report
