// The flight record is described once (FlightRecord::Visit): the columns of results.sql's flight
// table, the field list, the JSON keys and the MPI message agree, and a record with every field set
// (or every optional empty) survives store → load → JSON → MPI bit for bit. Also the schema
// version rule and the one name → enum convention.

#include <sqlite3.h>

#include <filesystem>
#include <limits>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/campaign/flight_row.h"
#include "engine/campaign/record_json.h"
#include "engine/campaign/store.h"
#include "engine/common/schema_version.h"
#include "engine/model/actuators.h"
#include "engine/model/state.h"
#include "engine/shc/flight.h"
#include "tests/campaign/store_test_support.h"
#include "tests/support/record_fields.h"
#include "tests/support/run_command.h"
#if SHC_TEST_MPI
#include "engine/campaign/mpi_runner.h"
#endif

namespace shc::campaign {
namespace {

using shc::test::EveryFieldSet;
using shc::test::EveryOptionalEmpty;
using shc::test::ExpectSameFields;
using shc::test::FieldBits;

struct TableColumn {
  std::string name, type;
  bool not_null;
};

// PRAGMA table_info(flight) of a database made from the embedded copy of schemas/results.sql.
std::vector<TableColumn> SchemaFlightColumns(std::int64_t* user_version) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open(":memory:", &db), SQLITE_OK);
  char* message = nullptr;
  EXPECT_EQ(sqlite3_exec(db, ResultsSchemaSql(), nullptr, nullptr, &message), SQLITE_OK) << message;
  sqlite3_free(message);
  std::vector<TableColumn> out;
  sqlite3_stmt* s = nullptr;
  sqlite3_prepare_v2(db, "SELECT name, type, \"notnull\" FROM pragma_table_info('flight') ORDER BY cid", -1, &s,
                     nullptr);
  while (sqlite3_step(s) == SQLITE_ROW) {
    out.push_back({reinterpret_cast<const char*>(sqlite3_column_text(s, 0)),
                   reinterpret_cast<const char*>(sqlite3_column_text(s, 1)), sqlite3_column_int(s, 2) != 0});
  }
  sqlite3_finalize(s);
  sqlite3_prepare_v2(db, "PRAGMA user_version", -1, &s, nullptr);
  sqlite3_step(s);
  *user_version = sqlite3_column_int64(s, 0);
  sqlite3_finalize(s);
  sqlite3_close(db);
  return out;
}

std::vector<std::string> Names(const std::vector<FlightColumn>& columns, bool hashed_only) {
  std::vector<std::string> out;
  for (const FlightColumn& c : columns) {
    if (!hashed_only || c.hashed) out.push_back(c.name);
  }
  return out;
}

// ---- one field list ---------------------------------------------------------------------------

TEST(RecordFieldsTest, ResultsSqlFlightColumnsAreTheFieldList) {
  std::int64_t version = 0;
  const std::vector<TableColumn> table = SchemaFlightColumns(&version);
  EXPECT_EQ(version, kResultsSchemaVersion) << "schemas/results.sql's PRAGMA user_version";
  const std::vector<FlightColumn>& fields = FlightColumns();
  ASSERT_EQ(table.size(), fields.size() + 1) << "flight has campaign_id plus one column per record field";
  EXPECT_EQ(table[0].name, "campaign_id");
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const TableColumn& t = table[i + 1];
    EXPECT_EQ(t.name, fields[i].name) << "column " << i + 1 << " of flight";
    EXPECT_EQ(t.type, fields[i].sql_type) << t.name;
    EXPECT_EQ(t.not_null, fields[i].not_null) << t.name << ": NOT NULL exactly for the non-optional fields";
  }
  // The wall-clock costs are the only fields outside the hash.
  std::vector<std::string> unhashed;
  for (const FlightColumn& c : fields) {
    if (!c.hashed) unhashed.push_back(c.name);
  }
  EXPECT_EQ(unhashed, (std::vector<std::string>{"synthesis_ms", "wall_ms"}));
}

TEST(RecordFieldsTest, JsonKeysAreTheColumns) {
  for (const FlightRecord& r : {EveryFieldSet(), EveryOptionalEmpty(), FlightRecord{}}) {
    for (const bool cost : {true, false}) {
      const nlohmann::json j = FlightRecordToJson(r, cost);
      std::vector<std::string> keys;
      for (const auto& [key, value] : j.items()) keys.push_back(key);
      std::vector<std::string> columns = Names(FlightColumns(), !cost);
      std::sort(columns.begin(), columns.end());  // JSON objects keep their keys sorted
      EXPECT_EQ(keys, columns) << (cost ? "with" : "without") << " cost";
    }
  }
}

TEST(RecordFieldsTest, EveryFieldSetLeavesNoFieldAtItsDefault) {
  const auto set = FieldBits(EveryFieldSet()), empty = FieldBits(EveryOptionalEmpty());
  const auto defaults = FieldBits(FlightRecord{});
  ASSERT_EQ(set.size(), FlightColumns().size());
  int optionals = 0;
  for (std::size_t i = 0; i < set.size(); ++i) {
    EXPECT_NE(set[i].second, defaults[i].second) << set[i].first << " is at its default";
    if (!FlightColumns()[i].not_null) {
      ++optionals;
      EXPECT_EQ(empty[i].second, "none") << set[i].first;
    } else {
      EXPECT_EQ(empty[i].second, set[i].second) << set[i].first;
    }
  }
  EXPECT_GT(optionals, 0);
}

// ---- names ---------------------------------------------------------------------------------------

TEST(RecordFieldsTest, ActuatorsAreNamedInTheJson) {
  FlightRecord r = EveryFieldSet();
  for (int a = -1; a < model::kNumFailableActuators; ++a) {
    r.fault_actuator = a;
    r.isolated_actuator = a;
    const nlohmann::json j = FlightRecordToJson(r);
    const std::string name = a < 0 ? "none" : model::ActuatorName(static_cast<model::Actuator>(a));
    EXPECT_EQ(j["fault_actuator"], name);
    EXPECT_EQ(j["isolated_actuator"], name);
    EXPECT_EQ(j["outcome"], "infeasible_synthesis");
  }
  EXPECT_EQ(FlightRecordToJson(r)["parameters_json"]["applied"]["actuator"], "back");
}

TEST(RecordFieldsTest, OneNameToEnumConventionRoundTripsEveryName) {
  for (const auto& row : model::kActuatorNames) EXPECT_EQ(model::ActuatorFromName(row.name), row.value);
  for (const auto& row : model::kFaultKindNames) EXPECT_EQ(model::FaultKindFromName(row.name), row.value);
  for (const auto& row : kArmNames) EXPECT_EQ(ArmFromName(row.name), row.value);
  for (const auto& row : kFlightOutcomeNames) EXPECT_EQ(FlightOutcomeFromName(row.name), row.value);
  for (const auto& row : kFlightOutcomeNames) EXPECT_STREQ(FlightOutcomeName(row.value), row.name);
  EXPECT_FALSE(model::ActuatorFromName("Left").has_value());
  EXPECT_FALSE(model::FaultKindFromName("").has_value());
  EXPECT_FALSE(ArmFromName("shc ").has_value());
  EXPECT_FALSE(FlightOutcomeFromName("crashed").has_value());
  EXPECT_STREQ(model::ActuatorIndexName(-1), "none");
  EXPECT_STREQ(model::ActuatorIndexName(3), "tail");
  EXPECT_STREQ(model::ActuatorIndexName(7), "?");
}

// ---- round trips -----------------------------------------------------------------------------

FlightRecord ThroughStore(const FlightRecord& r, const std::string& path) {
  {
    Result<std::unique_ptr<SqliteStore>> store = SqliteStore::Create(path, test::TestCampaign());
    EXPECT_TRUE(store.ok()) << FormatDiagnostics(store.errors());
    if (!store.ok()) return {};
    EXPECT_TRUE(store.value()->Write(r).ok());
    EXPECT_TRUE(store.value()->Commit().ok());
  }
  StoreOptions options;
  options.read_only = true;
  Result<std::unique_ptr<SqliteStore>> store = SqliteStore::Open(path, options);
  EXPECT_TRUE(store.ok()) << FormatDiagnostics(store.errors());
  if (!store.ok()) return {};
  Result<std::optional<FlightRecord>> read = store.value()->ReadFlight(r.flight_index, r.arm);
  EXPECT_TRUE(read.ok() && read.value().has_value());
  if (!read.ok() || !read.value()) return {};
  EXPECT_EQ(store.value()->ContentHash().value(), ContentHashOfRecords({r})) << "the row and the record hash alike";
  return *read.value();
}

FlightRecord ThroughJson(const FlightRecord& r) {
  const std::string text = FlightRecordToJson(r).dump(2);
  Result<FlightRecord> back = FlightRecordFromJson(nlohmann::json::parse(text));
  EXPECT_TRUE(back.ok()) << FormatDiagnostics(back.errors());
  return back.ok() ? back.value() : FlightRecord{};
}

TEST(RecordFieldsTest, EveryFieldSurvivesStoreLoadJsonMpiBitForBit) {
  const std::string dir = shc::test::FreshDirectory("record_fields_round_trip");
  int n = 0;
  for (const FlightRecord& original : {EveryFieldSet(), EveryOptionalEmpty()}) {
    const std::string which = n == 0 ? "every field set" : "every optional empty";
    const FlightRecord loaded = ThroughStore(original, dir + "/" + std::to_string(n++) + ".sqlite");
    ExpectSameFields(original, loaded, which + ": store → load");
    const FlightRecord from_json = ThroughJson(loaded);
    ExpectSameFields(original, from_json, which + ": → JSON → record");
#if SHC_TEST_MPI
    FlightResult result;
    result.record = from_json;
    const FlightRecord from_mpi = DeserializeFlightResult(SerializeFlightResult(result)).record;
    ExpectSameFields(original, from_mpi, which + ": → MPI message → record");
#endif
  }
}

// Sets field k to NaN if it is a (non-optional) double.
struct SetNan {
  std::size_t k;
  std::size_t i = 0;
  template <class T>
  void Field(const char*, T* v, const FieldInfo&) {
    if constexpr (std::is_same_v<T, double>) {
      if (i == k) *v = std::numeric_limits<double>::quiet_NaN();
    }
    ++i;
  }
};

TEST(RecordFieldsTest, StoreRefusesNanInEveryNotNullRealAndNamesTheField) {
  const std::string dir = shc::test::FreshDirectory("record_fields_nan");
  Result<std::unique_ptr<SqliteStore>> store = SqliteStore::Create(dir + "/a.sqlite", test::TestCampaign());
  ASSERT_TRUE(store.ok()) << FormatDiagnostics(store.errors());
  int refused = 0;
  for (std::size_t k = 0; k < FlightColumns().size(); ++k) {
    const FlightColumn& c = FlightColumns()[k];
    if (c.sql_type != "REAL" || !c.not_null) continue;
    FlightRecord r = EveryFieldSet();
    SetNan nan{k};
    r.Visit(&nan);
    const Status w = store.value()->Write(r);
    ASSERT_FALSE(w.ok()) << c.name;
    EXPECT_EQ(w.errors()[0].key, "flight." + c.name);
    EXPECT_NE(w.errors()[0].rule.find("is NaN"), std::string::npos) << w.errors()[0].rule;
    ++refused;
  }
  EXPECT_EQ(refused, 4) << "flight_time_s, time_saturated_s, synthesis_ms, wall_ms";
  // An optional double that is NaN is stored as NULL (absent), as documented.
  FlightRecord r = EveryFieldSet();
  r.t_fault = std::numeric_limits<double>::quiet_NaN();
  ASSERT_TRUE(store.value()->Write(r).ok());
  ASSERT_TRUE(store.value()->Commit().ok());
  const Result<std::optional<FlightRecord>> back = store.value()->ReadFlight(r.flight_index, r.arm);
  ASSERT_TRUE(back.ok() && back.value().has_value());
  EXPECT_FALSE(back.value()->t_fault.has_value());
}

TEST(RecordFieldsTest, NonFiniteDoublesSurviveJsonAndMpi) {
  FlightRecord r = EveryFieldSet();
  r.flight_time_s = std::numeric_limits<double>::infinity();
  r.t_fault = std::numeric_limits<double>::quiet_NaN();
  r.wall_ms = -std::numeric_limits<double>::infinity();
  r.max_tracking_error_m = -0.0;
  ExpectSameFields(r, ThroughJson(r), "JSON");
#if SHC_TEST_MPI
  FlightResult result;
  result.record = r;
  ExpectSameFields(r, DeserializeFlightResult(SerializeFlightResult(result)).record, "MPI");
#endif
}

TEST(RecordFieldsTest, JsonRefusesUnknownKeysWrongTypesAndUnknownNames) {
  nlohmann::json j = FlightRecordToJson(EveryFieldSet());
  j["t_fault"] = 1.0;  // the old spelling of t_fault_s
  j["fault_actuator"] = "middle";
  j["outcome"] = 3;
  j.erase("seed");
  const Result<FlightRecord> r = FlightRecordFromJson(j, "f.json");
  ASSERT_FALSE(r.ok());
  std::set<std::string> keys;
  for (const Diagnostic& d : r.errors()) {
    keys.insert(d.key);
    EXPECT_EQ(d.file, "f.json");
  }
  EXPECT_EQ(keys, (std::set<std::string>{"t_fault", "fault_actuator", "outcome", "seed"}));
  // The cost fields may be absent (a record printed without them).
  const Result<FlightRecord> no_cost = FlightRecordFromJson(FlightRecordToJson(EveryFieldSet(), false));
  ASSERT_TRUE(no_cost.ok()) << FormatDiagnostics(no_cost.errors());
  EXPECT_EQ(no_cost.value().wall_ms, 0.0);
}

#if SHC_TEST_MPI
// Field k of EveryFieldSet() in an otherwise default record.
FlightRecord OneFieldSet(std::size_t k) {
  FlightRecord r;
  shc::test::CopyField(EveryFieldSet(), k, &r);
  return r;
}

// Each field alone changed from its default: the message changes and carries exactly that change.
TEST(RecordFieldsTest, MpiMessageCarriesEachFieldOnItsOwn) {
  const FlightResult base;
  const std::string base_bytes = SerializeFlightResult(base);
  const std::vector<std::string> names = Names(FlightColumns(), false);
  for (std::size_t k = 0; k < names.size(); ++k) {
    FlightResult changed = base;
    changed.record = OneFieldSet(k);
    ASSERT_EQ(shc::test::DifferentFields(changed.record, base.record), std::vector<std::string>{names[k]});
    const std::string bytes = SerializeFlightResult(changed);
    EXPECT_NE(bytes, base_bytes) << names[k] << " is not in the MPI message";
    ExpectSameFields(changed.record, DeserializeFlightResult(bytes).record, names[k]);
  }
}
#endif

// ---- schema version -------------------------------------------------------------------------

TEST(SchemaVersionTest, OlderDatabaseIsRefusedWithTheMigrationCommands) {
  // With a schema at version 3, a version-1 file is migrated by two steps, on a copy.
  const std::string rule = SchemaVersionProblem(1, "runs/a.sqlite", 3);
  EXPECT_NE(rule.find("schema version 1 is older than this shc reads (3)"), std::string::npos) << rule;
  EXPECT_NE(rule.find("cp 'runs/a.sqlite' 'runs/a.sqlite.v3'"), std::string::npos) << rule;
  const std::size_t first = rule.find("sqlite3 'runs/a.sqlite.v3' < schemas/migrations/1_to_2.sql");
  const std::size_t second = rule.find("sqlite3 'runs/a.sqlite.v3' < schemas/migrations/2_to_3.sql");
  ASSERT_NE(first, std::string::npos) << rule;
  ASSERT_NE(second, std::string::npos) << rule;
  EXPECT_LT(first, second);
  EXPECT_EQ(SchemaVersionProblem(3, "a", 3), "");
  EXPECT_NE(SchemaVersionProblem(4, "a", 3).find("newer than this shc reads (3)"), std::string::npos);
  EXPECT_NE(SchemaVersionProblem(0, "a", 3).find("unknown schema version 0"), std::string::npos);
}

TEST(SchemaVersionTest, EveryOlderVersionHasItsMigrationFile) {
  for (int k = 1; k < kResultsSchemaVersion; ++k) {
    const std::string file = std::string(SHC_SOURCE_DIR) + "/schemas/migrations/" + std::to_string(k) + "_to_" +
                             std::to_string(k + 1) + ".sql";
    EXPECT_TRUE(std::filesystem::is_regular_file(file)) << file;
  }
  EXPECT_EQ(kSchemaVersion, kResultsSchemaVersion);
}

TEST(SchemaVersionTest, OpenRefusesAnOlderDatabase) {
  // Written as version 1 and relabelled 0: older than any shc reads, and not migratable.
  const std::string dir = shc::test::FreshDirectory("record_fields_version");
  const std::string path = dir + "/old.sqlite";
  test::WriteDatabase(path, {}, 1);
  ASSERT_EQ(test::RawExec(path, "PRAGMA user_version = 0"), "");
  const Result<std::unique_ptr<SqliteStore>> store = SqliteStore::Open(path);
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.errors()[0].key, "user_version");
  EXPECT_NE(store.errors()[0].rule.find("unknown schema version 0"), std::string::npos);
}

}  // namespace
}  // namespace shc::campaign
