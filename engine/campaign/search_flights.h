#pragma once
/// @file
/// What `shc campaign search` flies (docs/adaptive.md §2): a search point is a fault (actuator,
/// λ, onset, bias) and a noise seed; its flight is flight 0 of the spec (its world and scene) with
/// that abrupt fault and seed, built exactly as `shc fly SPEC --flight 0 --fault A:λ@t,bias=b
/// --seed S` builds it, so every search flight replays bit for bit with that command
/// (ReplayCommand). The objective of a worst-case search is a numeric flight-record field,
/// averaged over the k seeds FlightSeed(campaign seed, j), j < k (common random numbers across
/// arms and points); a difference of two arms subtracts the second arm's average on the same seeds.
///
/// Thread-safety: pure functions.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/campaign/spec.h"
#include "engine/shc/flight.h"

namespace shc::campaign {

/// The fault coordinates a search may move, by spec key.
inline constexpr const char* kSearchCoordinates[] = {"fault.lambda", "fault.time_s", "fault.bias"};

/// One search flight's fault and seed.
struct SearchPoint {
  int actuator = 0;        ///< 0..3 (left, right, back, tail)
  double lambda = 1.0;     ///< effectiveness λ
  double onset_s = 0.0;    ///< fault time [s]
  double bias = 0.0;       ///< ū
  std::uint64_t seed = 0;  ///< the flight's noise seed
};

/// The support [lo, hi] of a dispersed coordinate (Uniform, TruncatedNormal), std::nullopt when it
/// is a Constant, a Choice or an unbounded Normal ("not dispersed" over a bounded support).
std::optional<std::pair<double, double>> SearchSupport(const Dispersion& dispersion);
/// The spec's dispersion of `key` (one of kSearchCoordinates).
const Dispersion& CoordinateDispersion(const CampaignSpec& spec, const std::string& key);

/// Sets the coordinate `key` of `point` to `value`.
void SetCoordinate(const std::string& key, double value, SearchPoint* point);

/// The nominal point of stratum `actuator` with seed index 0: every coordinate at its dispersion's mean.
SearchPoint NominalPoint(const CampaignSpec& spec, int actuator);

/// The FlightSpec of `point` (flight 0 of the spec with the point's abrupt fault and seed).
FlightSpec SearchFlightSpec(const CampaignSpec& spec, const Design& design, const SearchPoint& point);

/// Whether `name` is a numeric field of FlightRecord (double, optional double, integer).
bool IsNumericRecordField(const std::string& name);
/// The value of numeric field `name` of `record`; NaN when the optional field is empty.
/// @throws std::logic_error if `name` is not a numeric field.
double RecordFieldValue(const FlightRecord& record, const std::string& name);

/// "shc fly SPEC --flight 0 --arm ARM --fault A:λ@t,bias=b --seed S" with every number printed
/// to round-trip (17 significant digits).
std::string ReplayCommand(const std::string& spec_path, const SearchPoint& point, const std::string& arm);

}  // namespace shc::campaign
