#pragma once
/// @file
/// The record of one flight in one arm: the injected ground truth, the FDD timeline and the FTC
/// outcome (docs/design.md §3, §6; docs/metrics.md §1). It is what a campaign stores per row and what
/// `shc fly --json` prints. Times in s from the start of the flight; an absent value (nothing
/// detected, nothing isolated, ...) is std::nullopt and stored as SQL NULL, never as 0.

#include <cstdint>
#include <optional>
#include <string>

namespace shc {

/// One of the outcomes of docs/design.md §3.
enum class FlightOutcome : int {
  kReachedGoal = 0,
  kCollision,
  kLostControl,
  kSaturatedUnrecovered,
  kTimeout,
  kInfeasibleSynthesis,
  kError,
};
const char* FlightOutcomeName(FlightOutcome outcome);
/// Parses a name of FlightOutcomeName; false if unknown.
bool FlightOutcomeFromName(const std::string& name, FlightOutcome* outcome);

struct FlightRecord {
  // ---- identity ----
  std::int64_t flight_index = 0;
  std::string arm = "shc";              ///< shc | reconfig_only | no_ftc | oracle_fdd
  std::uint64_t seed = 0;               ///< the flight's seed (campaign seed mixed with the index)
  /// Every sampled and every applied parameter of the flight, as a JSON object (canonical: keys
  /// sorted, numbers with 17 significant digits), so any flight replays from its row.
  std::string parameters_json = "{}";

  // ---- ground truth ----
  int fault_actuator = -1;              ///< 0..3 left, right, back, tail; −1 fault-free
  std::string fault_kind = "none";      ///< none | abrupt | incipient | stuck | hard_over
  std::optional<double> t_fault;        ///< onset [s]
  std::optional<double> fault_lambda;   ///< λ
  std::optional<double> fault_bias;     ///< ū (normalised)

  // ---- outcome ----
  FlightOutcome outcome = FlightOutcome::kTimeout;
  std::string message;                  ///< error text for kError, else a short reason or ""
  double flight_time_s = 0.0;

  // ---- FDD ----
  bool detected = false;                ///< alarm persisted at or after onset
  std::optional<double> t_alarm;        ///< first WSSR exceedance [s]
  std::optional<double> t_detect;       ///< persistence satisfied [s]
  std::optional<double> detection_delay_s;  ///< t_detect − t_fault
  bool false_alarm = false;             ///< a detection before onset (or in a fault-free flight)
  int false_alarm_count = 0;
  std::optional<double> wssr_max_pre_onset;   ///< max WSSR before onset (whole flight if fault-free)
  std::optional<double> wssr_max_post_onset;
  int isolated_actuator = -1;           ///< −1 none
  std::optional<double> t_isolate;
  std::optional<double> lambda_hat;
  std::optional<double> bias_hat;

  // ---- FTC / planning ----
  bool replanned = false;
  int replans = 0;
  std::optional<bool> in_safety_region_at_detection;
  std::optional<bool> reference_reachable;
  std::optional<double> min_clearance_m;      ///< min distance to an obstacle surface
  std::optional<double> max_tracking_error_m;
  std::optional<double> final_position_error_m;
  double time_saturated_s = 0.0;              ///< time with any actuator command clipped

  // ---- cost (excluded from content hashes) ----
  double synthesis_ms = 0.0;
  double wall_ms = 0.0;
};

}  // namespace shc
