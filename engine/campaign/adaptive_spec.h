#pragma once
/// @file
/// The adaptive tables of a campaign spec (docs/adaptive.md): `[stopping]` (sequential stopping,
/// stopping.h) and `[search]` (worst-case and boundary search, search.h). They say how a campaign
/// is flown or searched, not what a flight is, so they do not enter the spec hash: a database
/// flown with a `[stopping]` rule resumes under the same spec without it.
///
/// `[stopping]`: rule = "halfwidth(P(survive), arm=shc) <= 0.01" (grammar in stopping.h),
/// batch_flights (default 100, in [1, 10⁶]), confidence (default 0.95, in [0.5, 0.9999]).
///
/// `[search]` (search.h, search_flights.h):
///   mode = "worst_case" | "boundary" (required)
///   worst_case: objective = a numeric flight-record field (required), sense = "max" | "min"
///     (default max), arm (default the first arm), versus = another arm (the objective is then
///     f(arm) − f(versus) on the same seeds), coordinates = keys of kSearchCoordinates (default:
///     every one the spec disperses), evaluations (default 200, in [10, 100000]), global_share
///     (default 0.6, in [0.05, 0.95]), x_tolerance (default 1e-8, in [1e-15, 0.1]);
///   boundary: onsets_s = [t, ...] (required, each in [0, duration_s)), lambda_tolerance (default
///     0.005, in [1e-6, 0.5]), arms (default the campaign's arms);
///   both: actuators (default every actuator of fault.actuator; one stratum each), seeds = k
///     (default 1, in [1, 1000]).
/// A searched coordinate must be dispersed over a bounded support (uniform or truncated_normal);
/// a boundary needs fault.lambda dispersed so (its support is the bisection's bracket).
///
/// Thread-safety: a parsed AdaptiveSpec is an immutable value.

#include <optional>
#include <string>
#include <vector>

#include "engine/campaign/stopping.h"
#include "engine/common/result.h"

namespace shc::campaign {

struct CampaignSpec;

/// The table names this file reads (ParseCampaignSpec marks them as known).
inline constexpr const char* kAdaptiveSections[] = {"stopping", "search"};

enum class SearchMode { kWorstCase, kBoundary };

/// The `[search]` table.
struct SearchSpec {
  bool present = false;                  ///< the table is there
  SearchMode mode = SearchMode::kWorstCase;
  std::string objective;                 ///< record field (worst_case)
  bool maximise = true;
  Arm arm = Arm::kShc;
  std::optional<Arm> versus;
  std::vector<std::string> coordinates;  ///< searched keys, in kSearchCoordinates order
  std::vector<int> actuators;            ///< strata, actuator indices 0..3
  std::int64_t seeds = 1;
  std::int64_t evaluations = 200;
  double global_share = 0.6;
  double x_tolerance = 1e-8;
  std::vector<double> onsets_s;          ///< boundary
  double lambda_tolerance = 0.005;
  std::vector<Arm> arms;                 ///< boundary arms
};

/// Everything the adaptive tables say.
struct AdaptiveSpec {
  StoppingSpec stopping;  ///< [stopping]; rule absent when the table is absent
  SearchSpec search;      ///< [search]
};

/// Reads the adaptive tables of the spec `text` (TOML, already parsed once by ParseCampaignSpec,
/// so it parses) into spec->adaptive, after every other section has been read into `spec` (the
/// rules name its arms and dispersions). Every broken rule is appended to `errors` with the file,
/// line, column and dotted key.
void ReadAdaptiveSections(const std::string& text, const std::string& file, CampaignSpec* spec,
                          std::vector<Diagnostic>* errors);

}  // namespace shc::campaign
