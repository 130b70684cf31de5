#pragma once
// Test and benchmark helper: builds results databases with known contents on a plain SQLite
// connection, applying schemas/results.sql verbatim (not the engine's store) and writing rows with
// the engine's row codec (campaign/flight_row.h), plus a deterministic generator of
// plausible synthetic flight rows (counter-based hash of the flight index; no global RNG).

#include <sqlite3.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/campaign/flight_row.h"
#include "engine/shc/flight_record.h"

namespace shc::test {

/// A flight row with the values the report tests start from: reached the goal after 30 s, wall 1 ms,
/// seed index · 7919 + 1; every other field at FlightRecord's default.
inline FlightRecord TestFlight(std::int64_t index = 0, const std::string& arm = "shc") {
  FlightRecord f;
  f.flight_index = index;
  f.arm = arm;
  f.seed = static_cast<std::uint64_t>(index) * 7919u + 1u;
  f.outcome = FlightOutcome::kReachedGoal;
  f.flight_time_s = 30.0;
  f.wall_ms = 1.0;
  return f;
}

inline std::string ReadSchemaSql(const std::string& source_dir) {
  std::ifstream in(source_dir + "/schemas/results.sql");
  if (!in) throw std::runtime_error("cannot read " + source_dir + "/schemas/results.sql");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// A results database being written by a test.
class TestDatabase {
 public:
  TestDatabase(const std::string& path, const std::string& source_dir,
               const std::vector<std::string>& arms = {"shc"}, std::int64_t planned_flights = 0) {
    if (sqlite3_open(path.c_str(), &db_) != SQLITE_OK) throw std::runtime_error("cannot create " + path);
    Exec(ReadSchemaSql(source_dir));
    std::string arms_json = "[";
    for (std::size_t i = 0; i < arms.size(); ++i) arms_json += (i ? ",\"" : "\"") + arms[i] + "\"";
    arms_json += "]";
    Exec("INSERT INTO campaign (id, name, spec_text, spec_hash, seed, engine_version, git_sha, model_hash, "
         "lnn_hash, created_at, planned_flights, arms) VALUES (1, 'test', 'spec', 'spechash', 42, '0.1.0', "
         "'abc', 'modelhash', 'lnnhash', '2026-01-01T00:00:00Z', " + std::to_string(planned_flights) + ", '" +
         arms_json + "')");
    // The row codec of the engine (campaign/flight_row.h, FlightRecord::Visit), on this plain
    // connection: the schema is the file's, the columns and values the field list's.
    const std::string sql = campaign::FlightInsertSql();
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &insert_, nullptr) != SQLITE_OK) {
      throw std::runtime_error(std::string("prepare insert: ") + sqlite3_errmsg(db_));
    }
    Exec("BEGIN");
  }
  ~TestDatabase() { Close(); }
  TestDatabase(const TestDatabase&) = delete;
  TestDatabase& operator=(const TestDatabase&) = delete;

  /// Adds `f` as it is (campaign id 1).
  void Add(const FlightRecord& f) {
    sqlite3_reset(insert_);
    const std::vector<campaign::SqlValue> values = campaign::FlightRowValues(f);
    sqlite3_bind_int64(insert_, 1, 1);
    campaign::BindFlightRow(insert_, 2, values);
    if (sqlite3_step(insert_) != SQLITE_DONE) throw std::runtime_error(std::string("insert: ") + sqlite3_errmsg(db_));
  }

  void Exec(const std::string& sql) {
    char* message = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &message) != SQLITE_OK) {
      const std::string m = message ? message : "?";
      sqlite3_free(message);
      throw std::runtime_error("SQL failed: " + m + " in: " + sql.substr(0, 200));
    }
  }

  /// Commits and closes (the file is then complete).
  void Close() {
    if (db_ == nullptr) return;
    sqlite3_finalize(insert_);
    insert_ = nullptr;
    sqlite3_exec(db_, "COMMIT", nullptr, nullptr, nullptr);
    sqlite3_close(db_);
    db_ = nullptr;
  }

 private:
  sqlite3* db_ = nullptr;
  sqlite3_stmt* insert_ = nullptr;
};

/// SplitMix64 of (index, stream): a counter-based uniform in [0, 1).
inline double Uniform(std::uint64_t index, std::uint64_t stream) {
  std::uint64_t z = index * 0x9E3779B97F4A7C15ULL + stream * 0xD1B54A32D192ED03ULL + 0x632BE59BD9B4E019ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

/// A plausible synthetic flight: 20 % fault-free; actuator uniform; onset U(2, 12) s; λ U(0, 1);
/// detection more likely for severe faults; 90 % correct isolation; safety falls with delay and
/// severity, and is lower in arms other than "shc" (same fault and FDD draws in every arm).
inline FlightRecord SyntheticFlight(std::int64_t index, const std::string& arm) {
  const auto i = static_cast<std::uint64_t>(index);
  FlightRecord f = TestFlight(index, arm);
  const bool fault_free = Uniform(i, 1) < 0.2;
  f.wssr_max_pre_onset = 5.0 + 10.0 * Uniform(i, 2);
  if (fault_free) {
    f.false_alarm = Uniform(i, 3) < 0.01;
    f.false_alarm_count = f.false_alarm ? 1 : 0;
    if (f.false_alarm) f.wssr_max_pre_onset = 25.0 + 5.0 * Uniform(i, 4);
    f.outcome = Uniform(i, 5) < 0.995 ? FlightOutcome::kReachedGoal : FlightOutcome::kTimeout;
    return f;
  }
  f.fault_actuator = static_cast<int>(4.0 * Uniform(i, 6));
  f.fault_kind = "abrupt";
  f.t_fault = 2.0 + 10.0 * Uniform(i, 7);
  f.fault_lambda = Uniform(i, 8);
  f.fault_bias = -0.2 + 0.4 * Uniform(i, 9);
  f.wssr_max_post_onset = 10.0 + 60.0 * (1.0 - *f.fault_lambda) * Uniform(i, 10) + 15.0 * Uniform(i, 11);
  f.detected = Uniform(i, 12) < 0.99 - 0.25 * *f.fault_lambda;
  if (f.detected) {
    f.detection_delay_s = 0.04 + 2.0 * *f.fault_lambda * Uniform(i, 13) * Uniform(i, 14);
    f.t_detect = *f.t_fault + *f.detection_delay_s;
    f.t_alarm = f.t_detect;
    f.isolated_actuator = Uniform(i, 15) < 0.9 ? f.fault_actuator : (f.fault_actuator + 1) % 4;
    f.lambda_hat = *f.fault_lambda + 0.05 * (Uniform(i, 16) - 0.5);
    f.bias_hat = *f.fault_bias + 0.02 * (Uniform(i, 17) - 0.5);
  }
  const double delay = f.detection_delay_s.value_or(5.0);
  double p_safe = 0.98 - 0.25 * delay - 0.3 * (1.0 - *f.fault_lambda);
  if (arm != "shc") p_safe -= 0.25;
  const double u = Uniform(i, 18);
  if (u < p_safe) {
    f.outcome = FlightOutcome::kReachedGoal;
  } else {
    static constexpr FlightOutcome kFailures[] = {FlightOutcome::kCollision, FlightOutcome::kLostControl,
                                                  FlightOutcome::kSaturatedUnrecovered, FlightOutcome::kTimeout};
    f.outcome = kFailures[static_cast<int>(4.0 * Uniform(i, 19))];
  }
  return f;
}

}  // namespace shc::test
