#pragma once
/// @file
/// Read-only access to a results database (schemas/results.sql) for the report. Reads the
/// `campaign` table and the views only — never the `flight` table or engine code — so the report
/// and a `sqlite3` user read the same numbers. Works on merged shard databases (they are ordinary
/// results databases).
///
/// Error channel: everything caused by the file (missing, not SQLite, not an shc database, a
/// schema version this build does not read, an SQLite error) is a Result with a Diagnostic naming
/// the file.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/common/result.h"
#include "engine/common/schema_version.h"

namespace shc::report {

/// The one `PRAGMA user_version` of schemas/results.sql this build reads (a test checks that it
/// equals the file's).
inline constexpr int kSupportedSchemaVersion = kResultsSchemaVersion;
/// `PRAGMA application_id` of an shc results database ("SHC1").
inline constexpr std::int32_t kResultsApplicationId = 0x53484331;

/// The seven outcomes of docs/design.md §3, in the schema's order. "Safe" means reached_goal.
inline constexpr const char* kOutcomeNames[] = {"reached_goal", "collision", "lost_control",
                                                "saturated_unrecovered", "timeout",
                                                "infeasible_synthesis", "error"};
inline constexpr int kNumOutcomes = 7;
/// Failable actuators 0..3 (schema convention; −1 = none).
inline constexpr const char* kActuatorNames[] = {"left", "right", "back", "tail"};
inline constexpr int kNumActuators = 4;

/// One `campaign` row.
struct CampaignRow {
  std::int64_t id = 0;
  std::string name;
  std::string spec_hash;
  std::uint64_t seed = 0;
  std::string engine_version;
  std::string git_sha;
  std::string model_hash;
  std::string lnn_hash;
  std::string created_at;
  std::int64_t planned_flights = 0;
  std::vector<std::string> arms;  ///< from the JSON array in `campaign.arms`
};

/// One row of v_flight_fdd (the columns the report uses). Units as in the schema.
struct FlightRow {
  std::int64_t campaign_id = 0;
  std::int64_t flight_index = 0;
  std::string arm;
  int fault_actuator = -1;
  std::optional<double> t_fault_s;
  std::optional<double> fault_lambda;
  std::optional<double> fault_bias;
  std::string outcome;
  double flight_time_s = 0.0;
  bool detected = false;
  std::optional<double> detection_delay_s;
  bool false_alarm = false;
  std::int64_t false_alarm_count = 0;
  std::optional<double> wssr_max_pre_onset;
  std::optional<double> wssr_max_post_onset;
  int isolated_actuator = -1;
  std::optional<double> lambda_hat;
  std::optional<double> bias_hat;
  bool is_fault_free = false;
  bool correct_isolation = false;
  bool wrong_isolation = false;
  bool missed = false;
  double pre_onset_s = 0.0;
  /// The flight's world (docs/world.md) from parameters_json's applied world object; 0 when the
  /// flight flew in still air (no world object).
  double wind_speed_m_s = 0.0;
  double w20_m_s = 0.0;  ///< 0 also with turbulence = "none"
};

/// The aggregate views for one (campaign, arm); counts are 0 when a view has no row for the arm.
struct ViewCounts {
  // v_detection (faulty flights)
  std::int64_t detected = 0, faulty = 0, missed = 0;
  // v_false_alarm (all flights, and the fault-free split)
  std::int64_t false_alarm_flights = 0, flights = 0;
  std::int64_t false_alarm_fault_free = 0, fault_free = 0;
  std::int64_t alarm_count = 0;
  double exposure_h = 0.0;
  // v_isolation (faulty flights)
  std::int64_t correct_isolation = 0, isolation_n = 0, isolation_detected = 0, wrong_isolation = 0;
  // v_outcomes: outcome name → flights
  std::map<std::string, std::int64_t> outcomes;
  // v_isolation_confusion: (true actuator, isolated actuator) → flights
  std::map<std::pair<int, int>, std::int64_t> confusion;
  // v_detection_delay: the delays [s] of detected faulty flights
  std::vector<double> detection_delays_s;
};

/// Everything the report reads from one database.
struct DatabaseContents {
  std::string path;
  int schema_version = 0;
  std::vector<CampaignRow> campaigns;
  /// v_flight_fdd ordered by (campaign_id, arm, flight_index).
  std::vector<FlightRow> flights;
  /// (campaign id, arm) → the aggregate views.
  std::map<std::pair<std::int64_t, std::string>, ViewCounts> views;
};

/// Opens `path` read-only (SQLITE_OPEN_READONLY; the file is never modified), checks the
/// application id and that `PRAGMA user_version` is kSupportedSchemaVersion, and reads the
/// campaign rows and the views. Memory: one FlightRow per flight row (~200 B).
Result<DatabaseContents> ReadDatabase(const std::string& path);

}  // namespace shc::report
