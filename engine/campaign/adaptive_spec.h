#pragma once
/// @file
/// The adaptive tables of a campaign spec (docs/adaptive.md): `[stopping]` (sequential stopping,
/// stopping.h) and `[search]` (worst-case and boundary search, search.h). Their keys are listed
/// with the others in engine/campaign/spec_fields.h (VisitAdaptiveSections); this file holds what
/// they read into and the rules that depend on the rest of the spec (the arms, the dispersions).
/// They say how a campaign is flown or searched, not what a flight is, so they are not part of the
/// resolved spec and do not enter the spec hash: a database flown with a `[stopping]` rule resumes
/// under the same spec without it.
///
/// A searched coordinate must be dispersed over a bounded support (uniform or truncated_normal);
/// a boundary needs fault.lambda dispersed so (its support is the bisection's bracket).
///
/// Thread-safety: a parsed AdaptiveSpec is an immutable value.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "engine/campaign/stopping.h"
#include "engine/common/names.h"
#include "engine/common/result.h"

namespace shc::io {
class StrictTomlReader;
}

namespace shc::campaign {

struct CampaignSpec;

enum class SearchMode { kWorstCase, kBoundary };
inline constexpr std::array<NamedValue<SearchMode>, 2> kSearchModeNames{
    {{SearchMode::kWorstCase, "worst_case"}, {SearchMode::kBoundary, "boundary"}}};
inline constexpr std::array<NamedValue<bool>, 2> kSenseNames{{{true, "max"}, {false, "min"}}};

/// The `[search]` table.
struct SearchSpec {
  bool present = false;                  ///< the table is there
  SearchMode mode = SearchMode::kWorstCase;
  std::string objective;                 ///< record field (worst_case)
  bool maximise = true;
  std::string arm;                       ///< "" in the file: the campaign's first arm
  std::string versus;                    ///< "": none; else the objective is f(arm) − f(versus)
  std::vector<std::string> coordinates;  ///< searched keys, in kSearchCoordinates order
  std::vector<std::string> actuator_names;  ///< as written; empty: every actuator of fault.actuator
  std::vector<int> actuators;            ///< strata, actuator indices 0..3
  std::int64_t seeds = 1;
  std::int64_t evaluations = 200;
  double global_share = 0.6;
  double x_tolerance = 1e-8;
  std::vector<double> onsets_s;          ///< boundary
  double lambda_tolerance = 0.005;
  std::vector<std::string> arms;         ///< boundary arms; empty in the file: the campaign's arms
};

/// Everything the adaptive tables say.
struct AdaptiveSpec {
  StoppingSpec stopping;  ///< [stopping]; rule absent when the table is absent
  std::string stopping_rule_text;  ///< [stopping] rule as written
  SearchSpec search;      ///< [search]
};

/// The rules of [stopping] and [search] that depend on the rest of `spec` (read before them):
/// parses the rule, resolves the arms, strata and coordinates. Errors go to `r` (the table's reader).
void CheckStoppingTable(io::StrictTomlReader* r, CampaignSpec* spec);
void CheckSearchTable(io::StrictTomlReader* r, CampaignSpec* spec);

}  // namespace shc::campaign
