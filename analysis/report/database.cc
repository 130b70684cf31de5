#include "analysis/report/database.h"

#include <sqlite3.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <set>

#include <nlohmann/json.hpp>

#include "engine/common/results_schema.h"  // the text of schemas/results.sql (generated)
#include "engine/io/read_only_database.h"

namespace shc::report {
namespace {

Diagnostic FileError(const std::string& path, const std::string& key, const std::string& rule) {
  return Diagnostic{path, 0, 0, key, rule};
}

struct DbCloser {
  void operator()(sqlite3* db) const { sqlite3_close(db); }
};
struct StatementFinalizer {
  void operator()(sqlite3_stmt* s) const { sqlite3_finalize(s); }
};
using Db = std::unique_ptr<sqlite3, DbCloser>;
using Statement = std::unique_ptr<sqlite3_stmt, StatementFinalizer>;

// Runs `sql` and calls `row(stmt)` for every row; returns "" or SQLite's message.
template <class RowFn>
std::string Query(sqlite3* db, const char* sql, RowFn row) {
  sqlite3_stmt* raw = nullptr;
  if (sqlite3_prepare_v2(db, sql, -1, &raw, nullptr) != SQLITE_OK) {
    return sqlite3_errmsg(db);
  }
  Statement statement(raw);
  for (;;) {
    const int rc = sqlite3_step(raw);
    if (rc == SQLITE_DONE) return "";
    if (rc != SQLITE_ROW) return sqlite3_errmsg(db);
    row(raw);
  }
}

std::optional<double> OptionalReal(sqlite3_stmt* s, int column) {
  if (sqlite3_column_type(s, column) == SQLITE_NULL) return std::nullopt;
  return sqlite3_column_double(s, column);
}
std::int64_t Int(sqlite3_stmt* s, int column) { return sqlite3_column_int64(s, column); }
double Real(sqlite3_stmt* s, int column) { return sqlite3_column_double(s, column); }
std::string Text(sqlite3_stmt* s, int column) {
  const unsigned char* text = sqlite3_column_text(s, column);
  return text == nullptr ? std::string() : std::string(reinterpret_cast<const char*>(text));
}

constexpr const char* kFlightSql =
    "SELECT campaign_id, flight_index, arm, fault_actuator, t_fault_s, fault_lambda, fault_bias, "
    "outcome, flight_time_s, detected, detection_delay_s, false_alarm, false_alarm_count, "
    "wssr_max_pre_onset, wssr_max_post_onset, isolated_actuator, lambda_hat, bias_hat, "
    "is_fault_free, correct_isolation, wrong_isolation, missed, pre_onset_s, "
    "COALESCE(json_extract(parameters_json, '$.applied.world.wind_speed_m_s'), 0.0), "
    "COALESCE(json_extract(parameters_json, '$.applied.world.w20_m_s'), 0.0) "
    "FROM v_flight_fdd ORDER BY campaign_id, arm, flight_index";

// The file is an shc results database of a supported schema version whose required columns
// hold no NULL: its schema version, or the one diagnostic that refuses it.
Result<int> CheckedSchemaVersion(sqlite3* raw, const std::string& path) {
  std::int64_t application_id = 0;
  std::string error = Query(raw, "PRAGMA application_id", [&](sqlite3_stmt* s) { application_id = Int(s, 0); });
  if (!error.empty()) {
    return std::vector<Diagnostic>{FileError(path, "", "not an SQLite database (" + error + ")")};
  }
  if (application_id != kResultsApplicationId) {
    return std::vector<Diagnostic>{FileError(
        path, "application_id",
        "not an shc results database (PRAGMA application_id is " + std::to_string(application_id) +
            ", expected " + std::to_string(kResultsApplicationId) + ")")};
  }
  std::int64_t version = 0;
  error = Query(raw, "PRAGMA user_version", [&](sqlite3_stmt* s) { version = Int(s, 0); });
  if (!error.empty()) return std::vector<Diagnostic>{FileError(path, "user_version", error)};
  const std::string version_problem = SchemaVersionProblem(version, path, kSupportedSchemaVersion);
  if (!version_problem.empty()) return std::vector<Diagnostic>{FileError(path, "user_version", version_problem)};
  // A row with NULL where schemas/results.sql requires a value (a file whose schema was edited)
  // is refused, as hash, merge and replay refuse it, instead of being read as 0.
  for (const char* table : {"campaign", "flight"}) {
    const std::string tampered = io::NullInRequiredColumns(raw, shc::internal::kResultsSchemaSql, table);
    if (!tampered.empty()) return std::vector<Diagnostic>{FileError(path, table, tampered)};
  }
  return static_cast<int>(version);
}

// The campaign rows; a malformed arms list is a diagnostic. Returns the query's error ("" if none).
std::string ReadCampaignRows(sqlite3* raw, const std::string& path, DatabaseContents* out,
                             std::vector<Diagnostic>* errors) {
  DatabaseContents& contents = *out;
  return Query(raw,
              "SELECT id, name, spec_hash, seed, engine_version, git_sha, model_hash, lnn_hash, "
              "created_at, planned_flights, arms FROM campaign ORDER BY id",
              [&](sqlite3_stmt* s) {
                CampaignRow c;
                c.id = Int(s, 0);
                c.name = Text(s, 1);
                c.spec_hash = Text(s, 2);
                c.seed = static_cast<std::uint64_t>(Int(s, 3));
                c.engine_version = Text(s, 4);
                c.git_sha = Text(s, 5);
                c.model_hash = Text(s, 6);
                c.lnn_hash = Text(s, 7);
                c.created_at = Text(s, 8);
                c.planned_flights = Int(s, 9);
                const nlohmann::json arms = nlohmann::json::parse(Text(s, 10), nullptr, false);
                if (arms.is_array()) {
                  for (const auto& a : arms) {
                    if (a.is_string()) c.arms.push_back(a.get<std::string>());
                  }
                } else {
                  errors->push_back(FileError(path, "campaign.arms",
                                             "must be a JSON array of arm names (got '" + Text(s, 10) + "')"));
                }
                contents.campaigns.push_back(std::move(c));
              });
}

// The flight rows of v_flight_fdd with the world columns the report stratifies by.
std::string ReadFlightRows(sqlite3* raw, DatabaseContents* contents) {
  return Query(raw, kFlightSql, [&](sqlite3_stmt* s) {
          FlightRow f;
          f.campaign_id = Int(s, 0);
          f.flight_index = Int(s, 1);
          f.arm = Text(s, 2);
          f.fault_actuator = static_cast<int>(Int(s, 3));
          f.t_fault_s = OptionalReal(s, 4);
          f.fault_lambda = OptionalReal(s, 5);
          f.fault_bias = OptionalReal(s, 6);
          f.outcome = Text(s, 7);
          f.flight_time_s = Real(s, 8);
          f.detected = Int(s, 9) != 0;
          f.detection_delay_s = OptionalReal(s, 10);
          f.false_alarm = Int(s, 11) != 0;
          f.false_alarm_count = Int(s, 12);
          f.wssr_max_pre_onset = OptionalReal(s, 13);
          f.wssr_max_post_onset = OptionalReal(s, 14);
          f.isolated_actuator = static_cast<int>(Int(s, 15));
          f.lambda_hat = OptionalReal(s, 16);
          f.bias_hat = OptionalReal(s, 17);
          f.is_fault_free = Int(s, 18) != 0;
          f.correct_isolation = Int(s, 19) != 0;
          f.wrong_isolation = Int(s, 20) != 0;
          f.missed = Int(s, 21) != 0;
          f.pre_onset_s = Real(s, 22);
          f.wind_speed_m_s = Real(s, 23);
          f.w20_m_s = Real(s, 24);
          contents->flights.push_back(std::move(f));
        });
}

// The per-(campaign, arm) counts of the schema's views.
void ReadViews(sqlite3* raw, const std::string& path, DatabaseContents* contents, std::vector<Diagnostic>* errors) {
  auto check = [&](const std::string& what, const std::string& message) {
    if (!message.empty()) errors->push_back(FileError(path, what, message));
  };
  auto& views = contents->views;
  auto key = [](sqlite3_stmt* s) { return std::make_pair(Int(s, 0), Text(s, 1)); };
  check("v_detection", Query(raw, "SELECT campaign_id, arm, k, n, missed FROM v_detection",
                             [&](sqlite3_stmt* s) {
                               ViewCounts& v = views[key(s)];
                               v.detected = Int(s, 2);
                               v.faulty = Int(s, 3);
                               v.missed = Int(s, 4);
                             }));
  check("v_false_alarm",
        Query(raw,
              "SELECT campaign_id, arm, k, n, k_fault_free, n_fault_free, alarm_count, exposure_h "
              "FROM v_false_alarm",
              [&](sqlite3_stmt* s) {
                ViewCounts& v = views[key(s)];
                v.false_alarm_flights = Int(s, 2);
                v.flights = Int(s, 3);
                v.false_alarm_fault_free = Int(s, 4);
                v.fault_free = Int(s, 5);
                v.alarm_count = Int(s, 6);
                v.exposure_h = Real(s, 7);
              }));
  check("v_isolation", Query(raw, "SELECT campaign_id, arm, k, n, n_detected, wrong FROM v_isolation",
                             [&](sqlite3_stmt* s) {
                               ViewCounts& v = views[key(s)];
                               v.correct_isolation = Int(s, 2);
                               v.isolation_n = Int(s, 3);
                               v.isolation_detected = Int(s, 4);
                               v.wrong_isolation = Int(s, 5);
                             }));
  check("v_outcomes", Query(raw, "SELECT campaign_id, arm, outcome, n FROM v_outcomes",
                            [&](sqlite3_stmt* s) { views[key(s)].outcomes[Text(s, 2)] = Int(s, 3); }));
  check("v_isolation_confusion",
        Query(raw, "SELECT campaign_id, arm, true_actuator, isolated_actuator, n FROM v_isolation_confusion",
              [&](sqlite3_stmt* s) {
                views[key(s)].confusion[{static_cast<int>(Int(s, 2)), static_cast<int>(Int(s, 3))}] = Int(s, 4);
              }));
  check("v_detection_delay",
        Query(raw, "SELECT campaign_id, arm, detection_delay_s FROM v_detection_delay ORDER BY campaign_id, arm, flight_index",
              [&](sqlite3_stmt* s) { views[key(s)].detection_delays_s.push_back(Real(s, 2)); }));

}

// Every flight must belong to a campaign row (the schema's REFERENCES is not enforced by SQLite
// without PRAGMA foreign_keys).
void CheckFlightsHaveCampaigns(const std::string& path, const DatabaseContents& contents,
                               std::vector<Diagnostic>* errors) {
  std::set<std::int64_t> ids;
  for (const CampaignRow& c : contents.campaigns) ids.insert(c.id);
  for (const FlightRow& f : contents.flights) {
    if (ids.count(f.campaign_id) == 0) {
      errors->push_back(FileError(path, "flight.campaign_id",
                                 "flight " + std::to_string(f.flight_index) + " (arm " + f.arm +
                                     ") refers to campaign " + std::to_string(f.campaign_id) +
                                     ", which has no campaign row"));
      break;
    }
  }
}

}  // namespace

Result<DatabaseContents> ReadDatabase(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    return std::vector<Diagnostic>{FileError(path, "", "no such results database (not a regular file)")};
  }
  // Read-only (immutable where safe): works without write permission and leaves no -wal or
  // -shm beside the input, accepted or rejected.
  std::string open_error;
  sqlite3* raw = io::OpenReadOnlyDatabase(path, &open_error);
  Db db(raw);
  if (raw == nullptr) return std::vector<Diagnostic>{FileError(path, "", open_error)};
  Result<int> version = CheckedSchemaVersion(raw, path);
  if (!version.ok()) return version.errors();
  DatabaseContents contents;
  contents.path = path;
  contents.schema_version = version.value();

  std::vector<Diagnostic> errors;
  auto check = [&](const std::string& what, const std::string& message) {
    if (!message.empty()) errors.push_back(FileError(path, what, message));
  };
  // One read transaction: every query sees the same snapshot, even while a campaign is still
  // committing batches to the database (WAL).
  check("BEGIN", Query(raw, "BEGIN", [](sqlite3_stmt*) {}));
  check("campaign", ReadCampaignRows(raw, path, &contents, &errors));
  check("v_flight_fdd", ReadFlightRows(raw, &contents));
  ReadViews(raw, path, &contents, &errors);
  Query(raw, "COMMIT", [](sqlite3_stmt*) {});  // ends the read transaction; nothing was written

  if (errors.empty() && contents.campaigns.empty()) {
    errors.push_back(FileError(path, "campaign", "the database has no campaign row"));
  }
  CheckFlightsHaveCampaigns(path, contents, &errors);
  if (!errors.empty()) return errors;
  return contents;
}

}  // namespace shc::report
