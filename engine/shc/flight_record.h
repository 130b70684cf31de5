#pragma once
/// @file
/// The record of one flight in one arm: the injected ground truth, the FDD timeline and the FTC
/// outcome (docs/design.md §3, §6; docs/metrics.md §1). It is what a campaign stores per row and what
/// `shc fly --json` prints. Times in s from the start of the flight; an absent value (nothing
/// detected, nothing isolated, ...) is std::nullopt and stored as SQL NULL, never as 0.
///
/// `FlightRecord::Visit` lists the fields once, in column order. That list drives the columns of
/// the `flight` table (schemas/results.sql is checked against it by tests/campaign/record_fields_test),
/// the row codec and the content hash (campaign/flight_row.h), the JSON (campaign/record_json.h)
/// and the MPI wire format (campaign/mpi_runner.cc). Adding a field is one line here plus a schema
/// migration (CONTRIBUTING.md, "Adding a record field").

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "engine/common/names.h"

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
/// The outcomes' names (common/names.h), as stored in the `outcome` column.
inline constexpr std::array<NamedValue<FlightOutcome>, 7> kFlightOutcomeNames{{
    {FlightOutcome::kReachedGoal, "reached_goal"},
    {FlightOutcome::kCollision, "collision"},
    {FlightOutcome::kLostControl, "lost_control"},
    {FlightOutcome::kSaturatedUnrecovered, "saturated_unrecovered"},
    {FlightOutcome::kTimeout, "timeout"},
    {FlightOutcome::kInfeasibleSynthesis, "infeasible_synthesis"},
    {FlightOutcome::kError, "error"},
}};
const char* FlightOutcomeName(FlightOutcome outcome);
/// The outcome named `name`, or std::nullopt.
std::optional<FlightOutcome> FlightOutcomeFromName(std::string_view name);

/// How a field reads to a person, where its stored form is not what they read.
enum class FieldForm {
  kPlain,
  kActuator,  ///< an actuator index (−1 = none): stored as the index, read (JSON) as its name
  kJsonText,  ///< JSON text: stored as text, read (JSON) as the value it holds
};

/// What the field list says of one field besides its name and C++ type. The SQL type follows from
/// the C++ type (integers and bools INTEGER, doubles REAL, strings and enums TEXT) and the
/// nullability from std::optional.
struct FieldInfo {
  const char* unit = "";  ///< "s", "m", "ms", or "" for a count, a name or a dimensionless value
  const char* doc = "";
  bool hashed = true;     ///< enters the content hash (false only for the wall-clock costs)
  FieldForm form = FieldForm::kPlain;
};

struct FlightRecord {
  // identity
  std::int64_t flight_index = 0;
  std::string arm = "shc";
  std::uint64_t seed = 0;
  std::string parameters_json = "{}";
  // ground truth
  int fault_actuator = -1;
  std::string fault_kind = "none";
  std::optional<double> t_fault;
  std::optional<double> fault_lambda;
  std::optional<double> fault_bias;
  // outcome
  FlightOutcome outcome = FlightOutcome::kTimeout;
  std::string message;
  double flight_time_s = 0.0;
  // FDD
  bool detected = false;
  std::optional<double> t_alarm;
  std::optional<double> t_detect;
  std::optional<double> detection_delay_s;
  bool false_alarm = false;
  int false_alarm_count = 0;
  std::optional<double> wssr_max_pre_onset;
  std::optional<double> wssr_max_post_onset;
  int isolated_actuator = -1;
  std::optional<double> t_isolate;
  std::optional<double> lambda_hat;
  std::optional<double> bias_hat;
  // FTC / planning
  bool replanned = false;
  int replans = 0;
  std::optional<bool> in_safety_region_at_detection;
  std::optional<bool> reference_reachable;
  std::optional<double> min_clearance_m;
  std::optional<double> max_tracking_error_m;
  std::optional<double> final_position_error_m;
  double time_saturated_s = 0.0;
  // cost (wall clock)
  double synthesis_ms = 0.0;
  double wall_ms = 0.0;
  // safety (engine/shc/safety_monitor.h)
  bool survived = false;
  bool mission_complete = false;
  std::optional<bool> recovered;
  std::optional<double> t_recover_s;
  std::optional<double> max_deviation_after_fault_m;
  std::optional<double> t_unsafe_s;
  std::string safety_violation;
  std::optional<double> fault_path_fraction;

  /// Calls v->Field(name, &member, FieldInfo) for every field, in column order. `name` is the SQL
  /// column and the JSON key.
  template <class V> void Visit(V* v) { Fields(*this, v); }
  template <class V> void Visit(V* v) const { Fields(*this, v); }

 private:
  template <class Self, class V>
  static void Fields(Self& r, V* v) {
    v->Field("flight_index", &r.flight_index, {.doc = "index of the flight in the campaign"});
    v->Field("arm", &r.arm, {.doc = "shc | reconfig_only | no_ftc | oracle_fdd"});
    v->Field("seed", &r.seed, {.doc = "the flight's seed (campaign seed mixed with the index); "
                                      "stored as the signed INTEGER with the same bits"});
    v->Field("parameters_json", &r.parameters_json,
             {.doc = "every sampled and applied parameter (canonical JSON), so the flight replays from its row",
              .form = FieldForm::kJsonText});
    v->Field("fault_actuator", &r.fault_actuator,
             {.doc = "faulty actuator: left | right | back | tail | none (stored 0..3, -1)",
              .form = FieldForm::kActuator});
    v->Field("fault_kind", &r.fault_kind, {.doc = "none | abrupt | incipient | stuck | hard_over"});
    v->Field("t_fault_s", &r.t_fault, {.unit = "s", .doc = "fault onset"});
    v->Field("fault_lambda", &r.fault_lambda, {.doc = "injected effectiveness λ"});
    v->Field("fault_bias", &r.fault_bias, {.doc = "injected bias ū (normalised servo units)"});
    v->Field("outcome", &r.outcome, {.doc = "how the flight ended (kFlightOutcomeNames)"});
    v->Field("message", &r.message, {.doc = "error text for error, else a short reason or empty"});
    v->Field("flight_time_s", &r.flight_time_s, {.unit = "s", .doc = "time flown"});
    v->Field("detected", &r.detected, {.doc = "an alarm persisted at or after onset"});
    v->Field("t_alarm_s", &r.t_alarm, {.unit = "s", .doc = "first WSSR exceedance"});
    v->Field("t_detect_s", &r.t_detect, {.unit = "s", .doc = "persistence satisfied"});
    v->Field("detection_delay_s", &r.detection_delay_s, {.unit = "s", .doc = "t_detect - t_fault"});
    v->Field("false_alarm", &r.false_alarm, {.doc = "a detection before onset (or in a fault-free flight)"});
    v->Field("false_alarm_count", &r.false_alarm_count, {.doc = "detections before onset"});
    v->Field("wssr_max_pre_onset", &r.wssr_max_pre_onset,
             {.doc = "max WSSR before onset (whole flight if fault-free)"});
    v->Field("wssr_max_post_onset", &r.wssr_max_post_onset, {.doc = "max WSSR from onset on"});
    v->Field("isolated_actuator", &r.isolated_actuator,
             {.doc = "isolated actuator: left | right | back | tail | none (stored 0..3, -1)",
              .form = FieldForm::kActuator});
    v->Field("t_isolate_s", &r.t_isolate, {.unit = "s", .doc = "first isolation"});
    v->Field("lambda_hat", &r.lambda_hat, {.doc = "estimated effectiveness"});
    v->Field("bias_hat", &r.bias_hat, {.doc = "estimated bias"});
    v->Field("replanned", &r.replanned, {.doc = "the reference was switched at least once"});
    v->Field("replans", &r.replans, {.doc = "number of reference switches"});
    v->Field("in_safety_region_at_detection", &r.in_safety_region_at_detection,
             {.doc = "the state was in the safety region at detection"});
    v->Field("reference_reachable", &r.reference_reachable, {.doc = "the next reference was reachable"});
    v->Field("min_clearance_m", &r.min_clearance_m, {.unit = "m", .doc = "min distance to an obstacle surface"});
    v->Field("max_tracking_error_m", &r.max_tracking_error_m, {.unit = "m", .doc = "max distance to the reference"});
    v->Field("final_position_error_m", &r.final_position_error_m,
             {.unit = "m", .doc = "distance to the goal at the end"});
    v->Field("time_saturated_s", &r.time_saturated_s, {.unit = "s", .doc = "time with any actuator command clipped"});
    v->Field("synthesis_ms", &r.synthesis_ms, {.unit = "ms", .doc = "controller synthesis time", .hashed = false});
    v->Field("wall_ms", &r.wall_ms, {.unit = "ms", .doc = "wall-clock time of the flight", .hashed = false});
    v->Field("survived", &r.survived, {.doc = "no loss of control, collision, corridor exit or unrecovered saturation ([safety])"});
    v->Field("mission_complete", &r.mission_complete, {.doc = "survived and at the goal within tolerance by the deadline"});
    v->Field("recovered", &r.recovered, {.doc = "back within the recovery tolerance of the reference at the end, held (fault flights)"});
    v->Field("t_recover_s", &r.t_recover_s, {.unit = "s", .doc = "time from onset to the start of the final in-tolerance run"});
    v->Field("max_deviation_after_fault_m", &r.max_deviation_after_fault_m, {.unit = "m", .doc = "max distance from the path from onset on"});
    v->Field("t_unsafe_s", &r.t_unsafe_s, {.unit = "s", .doc = "first broken survival rule"});
    v->Field("safety_violation", &r.safety_violation, {.doc = "that rule: corridor | attitude | rotor_speed | collision | non_finite | saturation | outcome <name>; empty if survived"});
    v->Field("fault_path_fraction", &r.fault_path_fraction, {.doc = "where on the path the fault began: arc length at onset / path length"});
  }
};

}  // namespace shc
