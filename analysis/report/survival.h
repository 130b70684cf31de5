#pragma once
/// @file
/// The survival sections of the report (docs/REPORT.md, docs/outcomes.md): per campaign
/// and arm P(survive) and P(mission) (and P(recovered) of the faulty flights) with Wilson and
/// Clopper–Pearson intervals; per pair of arms the paired tables of survival and of mission
/// success with the exact McNemar test, and the discordant survival pairs (flights one arm survived
/// and the other did not) with the fault, both outcomes and the `shc replay` commands that re-fly
/// them; per arm the onsets of the faulty flights that were not survived, binned along the flight.
///
/// Read from the views v_survival and v_safety_pairs of schemas/results.sql only, so every number
/// equals a `sqlite3` query on the database. JSON member `survival` of the report document (an
/// array, one object per campaign, in the order of `campaigns`; schemas/report.schema.json).
///
/// Thread-safety: reentrant (no global state).

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/report/format.h"
#include "engine/common/result.h"

namespace shc::report {

/// Discordant survival pairs listed per pair of arms (the counts are always complete).
inline constexpr std::size_t kMaxDiscordantListed = 200;
/// Onset bins of the not-survived table: this many equal-width bins over the campaign's onsets.
inline constexpr int kUnsurvivedOnsetBins = 5;

/// Reads the survival views of `database_path` and sets (*report)["survival"]. Errors name the file.
std::vector<Diagnostic> AddSurvival(const std::string& database_path, nlohmann::json* report);

/// The "survival" section from report["survival"] (format.cc's kSections, after the summary): per arm
/// P(survive), P(mission), P(recovered | fault); McNemar on both; the not-survived faults by onset.
void LayoutSurvival(const nlohmann::json& report, Section* x);
/// The "discordant" section: per pair of arms the flights one survived and the other did not.
void LayoutDiscordant(const nlohmann::json& report, Section* x);

/// `shc replay <database> --flight <index> --arm <arm>`.
std::string ReplayCommand(const std::string& database_path, std::int64_t flight_index, const std::string& arm);

}  // namespace shc::report
