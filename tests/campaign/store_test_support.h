#pragma once
// Records and campaigns for the store tests: deterministic, varied, with and without nullopts.

#include <sqlite3.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/campaign/store.h"
#include "engine/shc/flight_record.h"
#include "tests/support/record_fields.h"

namespace shc::campaign::test {

inline CampaignInfo TestCampaign() {
  CampaignInfo c;
  c.name = "store-test";
  c.spec_text = "[campaign]\nname = \"store-test\"\n";
  c.spec_hash = "0123456789abcdef";
  c.seed = 0xfedcba9876543210ULL;  // > 2^63: exercises the signed storage of seeds
  c.engine_version = "0.1.0";
  c.git_sha = "abcdef123456";
  c.model_hash = "1111222233334444";
  c.lnn_hash = "5555666677778888";
  c.created_at = "2024-01-01T00:00:00Z";
  c.planned_flights = 1000;
  c.arms = {"shc", "no_ftc"};
  return c;
}

/// A record whose every field depends on (index, arm); every fifth flight is fault-free (nullopts).
inline FlightRecord MakeRecord(std::int64_t index, const std::string& arm = "shc") {
  FlightRecord r;
  const double x = static_cast<double>(index) + (arm == "shc" ? 0.25 : 0.5);
  r.flight_index = index;
  r.arm = arm;
  r.seed = 0x9e3779b97f4a7c15ULL * static_cast<std::uint64_t>(index + 1);
  r.parameters_json = "{\"index\":" + std::to_string(index) + "}";
  r.flight_time_s = 40.0 + x / 7.0;
  r.wall_ms = 100.0 + x;
  r.synthesis_ms = 3.0 * x;
  r.time_saturated_s = x / 100.0;
  r.false_alarm_count = static_cast<int>(index % 3);
  r.false_alarm = r.false_alarm_count > 0;
  r.wssr_max_pre_onset = 1.0 / 3.0 + x;
  if (index % 5 == 0) {
    r.outcome = FlightOutcome::kReachedGoal;
    return r;  // fault-free: ground truth and FDD results stay nullopt / -1
  }
  r.fault_actuator = static_cast<int>(index % 4);
  r.fault_kind = index % 2 == 0 ? "abrupt" : "stuck";
  r.t_fault = 2.0 + x / 10.0;
  r.fault_lambda = 0.2 + 0.001 * x;
  r.fault_bias = index % 3 == 0 ? std::optional<double>{} : std::optional<double>{-0.1 * x};
  r.outcome = index % 7 == 0 ? FlightOutcome::kCollision : FlightOutcome::kReachedGoal;
  r.message = index % 7 == 0 ? "entered obstacle 2" : "";
  r.detected = index % 11 != 0;
  if (r.detected) {
    r.t_alarm = *r.t_fault + 0.1;
    r.t_detect = *r.t_fault + 0.3;
    r.detection_delay_s = *r.t_detect - *r.t_fault;
    r.isolated_actuator = index % 13 == 0 ? (r.fault_actuator + 1) % 4 : r.fault_actuator;
    r.t_isolate = *r.t_detect + 0.5;
    r.lambda_hat = *r.fault_lambda * 1.01;
    r.bias_hat = r.fault_bias;
    r.in_safety_region_at_detection = index % 2 == 0;
    r.reference_reachable = index % 3 != 0;
    r.replanned = !*r.reference_reachable;
    r.replans = r.replanned ? 1 : 0;
  }
  r.wssr_max_post_onset = 50.0 + x;
  r.min_clearance_m = 0.5 + x / 1000.0;
  r.max_tracking_error_m = 1e-3 * x;
  r.final_position_error_m = index % 4 == 0 ? std::optional<double>{} : std::optional<double>{0.2};
  return r;
}

inline std::vector<FlightRecord> MakeRecords(std::int64_t count, const std::vector<std::string>& arms = {"shc"}) {
  std::vector<FlightRecord> out;
  for (std::int64_t i = 0; i < count; ++i) {
    for (const std::string& arm : arms) out.push_back(MakeRecord(i, arm));
  }
  return out;
}

/// Every field equal, doubles bit for bit (so −0.0 is not 0.0; NaN never occurs in these records).
inline void ExpectSameRecord(const FlightRecord& a, const FlightRecord& b) { shc::test::ExpectSameFields(a, b); }

/// Runs one SQL statement on a raw connection (test set-up and inspection); "" on success.
inline std::string RawExec(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  sqlite3_open(path.c_str(), &db);
  char* message = nullptr;
  std::string error;
  if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message) != SQLITE_OK) {
    error = message != nullptr ? message : "error";
  }
  sqlite3_free(message);
  sqlite3_close(db);
  return error;
}

/// First column of the first row of a query, as text ("<null>" for NULL, "<error: ...>").
inline std::string RawQuery(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
  sqlite3_stmt* s = nullptr;
  std::string out;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr) != SQLITE_OK) {
    out = std::string("<error: ") + sqlite3_errmsg(db) + ">";
  } else if (sqlite3_step(s) == SQLITE_ROW) {
    const unsigned char* t = sqlite3_column_text(s, 0);
    out = t == nullptr ? "<null>" : reinterpret_cast<const char*>(t);
  } else {
    out = "<no row>";
  }
  sqlite3_finalize(s);
  sqlite3_close(db);
  return out;
}

/// Creates `path` holding `records`, committed in batches of `batch`.
inline void WriteDatabase(const std::string& path, const std::vector<FlightRecord>& records, std::size_t batch,
                          const CampaignInfo& campaign = TestCampaign()) {
  Result<std::unique_ptr<SqliteStore>> store = SqliteStore::Create(path, campaign);
  ASSERT_TRUE(store.ok()) << FormatDiagnostics(store.errors());
  for (std::size_t i = 0; i < records.size(); ++i) {
    Status w = store.value()->Write(records[i]);
    ASSERT_TRUE(w.ok()) << FormatDiagnostics(w.errors());
    if ((i + 1) % batch == 0) {
      ASSERT_TRUE(store.value()->Commit().ok());
    }
  }
  ASSERT_TRUE(store.value()->Commit().ok());
}

}  // namespace shc::campaign::test
