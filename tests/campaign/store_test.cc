// SqliteStore, MemorySink, ContentHash and Merge: schema identity and version refusal, round trip
// with NULLs, the order/batch-independent content hash, and merging shards.

#include "engine/campaign/store.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "engine/campaign/flight_row.h"
#include "engine/common/schema_version.h"
#include "tests/campaign/store_test_support.h"
#include "tests/support/run_command.h"

namespace shc::campaign {
namespace {

namespace fs = std::filesystem;
using test::MakeRecord;
using test::MakeRecords;
using test::RawExec;
using test::RawQuery;
using test::TestCampaign;
using test::WriteDatabase;

std::string Joined(const std::vector<Diagnostic>& errors) { return FormatDiagnostics(errors); }

std::vector<std::string> FilesIn(const std::string& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

// ---- schema ------------------------------------------------------------------------------------

TEST(StoreSchemaTest, EmbeddedSchemaIsTheSqlFile) {
  std::ifstream in(std::string(SHC_SOURCE_DIR) + "/schemas/results.sql", std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  ASSERT_FALSE(ss.str().empty());
  EXPECT_EQ(std::string(ResultsSchemaSql()), ss.str());
}

TEST(StoreSchemaTest, CreateWritesVersionApplicationIdWalAndCampaign) {
  const std::string dir = shc::test::FreshDirectory("store_create");
  const std::string path = dir + "/a.sqlite";
  WriteDatabase(path, {}, 1);
  EXPECT_EQ(RawQuery(path, "PRAGMA user_version"), std::to_string(kSchemaVersion));
  EXPECT_EQ(RawQuery(path, "PRAGMA application_id"), std::to_string(kApplicationId));
  EXPECT_EQ(RawQuery(path, "PRAGMA journal_mode"), "wal");
  EXPECT_EQ(RawQuery(path, "SELECT arms FROM campaign"), "[\"shc\",\"no_ftc\"]");

  Result<std::unique_ptr<SqliteStore>> store = SqliteStore::Open(path);
  ASSERT_TRUE(store.ok()) << Joined(store.errors());
  const CampaignInfo& c = store.value()->campaign();
  const CampaignInfo expected = TestCampaign();
  EXPECT_EQ(c.seed, expected.seed);
  EXPECT_EQ(c.spec_text, expected.spec_text);
  EXPECT_EQ(c.arms, expected.arms);
  EXPECT_EQ(c.created_at, expected.created_at);
  EXPECT_TRUE(CompareCampaigns(expected, "x", c, "y").empty());
}

TEST(StoreSchemaTest, CreateRefusesAnExistingFile) {
  const std::string dir = shc::test::FreshDirectory("store_exists");
  const std::string path = dir + "/a.sqlite";
  std::ofstream(path) << "keep me";
  Result<std::unique_ptr<SqliteStore>> store = SqliteStore::Create(path, TestCampaign());
  ASSERT_FALSE(store.ok());
  EXPECT_NE(Joined(store.errors()).find(path), std::string::npos);
  EXPECT_NE(Joined(store.errors()).find("already exists"), std::string::npos);
  EXPECT_EQ(shc::test::ReadAll(path), "keep me");
}

TEST(StoreSchemaTest, RefusesNewerUnknownAndForeignDatabases) {
  const std::string dir = shc::test::FreshDirectory("store_versions");
  struct Case {
    std::string name;
    std::function<void(const std::string&)> make;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"newer",
       [](const std::string& p) {
         WriteDatabase(p, {MakeRecord(1)}, 1);
         RawExec(p, "PRAGMA user_version = " + std::to_string(kResultsSchemaVersion + 1));
       },
       "schema version " + std::to_string(kResultsSchemaVersion + 1) + " is newer than this shc reads (" +
           std::to_string(kResultsSchemaVersion) + ")"},
      {"unknown_zero", [](const std::string& p) { WriteDatabase(p, {}, 1); RawExec(p, "PRAGMA user_version = 0"); },
       "unknown schema version 0"},
      {"unknown_negative", [](const std::string& p) { WriteDatabase(p, {}, 1); RawExec(p, "PRAGMA user_version = -3"); },
       "unknown schema version -3"},
      {"foreign_sqlite", [](const std::string& p) { RawExec(p, "CREATE TABLE t (x); PRAGMA user_version = 1"); },
       "not an shc results database (application_id 0"},
      {"text_file", [](const std::string& p) { std::ofstream(p) << "flight_index,arm\n1,shc\n" << std::string(600, 'x'); },
       "not an shc results database (file is not a database)"},
      {"empty_file", [](const std::string& p) { std::ofstream{p}; }, "not an shc results database"},
      {"missing", [](const std::string&) {}, "no such file"},
  };
  for (const Case& c : cases) {
    const std::string path = dir + "/" + c.name + ".sqlite";
    c.make(path);
    const std::vector<std::string> before = FilesIn(dir);
    for (bool read_only : {false, true}) {
      StoreOptions options;
      options.read_only = read_only;
      Result<std::unique_ptr<SqliteStore>> store = SqliteStore::Open(path, options);
      ASSERT_FALSE(store.ok()) << c.name;
      const std::string message = Joined(store.errors());
      EXPECT_NE(message.find(path), std::string::npos) << c.name << ": " << message;
      EXPECT_NE(message.find(c.message), std::string::npos) << c.name << ": " << message;
    }
    EXPECT_EQ(FilesIn(dir), before) << c.name << ": a refused file must not be touched";
    Result<std::string> hash = ContentHash(path);
    EXPECT_FALSE(hash.ok()) << c.name;
  }
}

// ---- round trip ---------------------------------------------------------------------------------

TEST(StoreRoundTripTest, EveryFieldWithNullsAndValues) {
  const std::string dir = shc::test::FreshDirectory("store_roundtrip");
  const std::string path = dir + "/a.sqlite";
  std::vector<FlightRecord> records = MakeRecords(30, {"shc", "no_ftc"});
  FlightRecord extreme = MakeRecord(31);
  extreme.seed = std::numeric_limits<std::uint64_t>::max();
  extreme.message = std::string("quote ' and \"json\", nul-free unicode λ ×");
  extreme.max_tracking_error_m = std::numeric_limits<double>::infinity();
  extreme.lambda_hat = -0.0;
  extreme.bias_hat = std::numeric_limits<double>::denorm_min();
  extreme.outcome = FlightOutcome::kError;
  records.push_back(extreme);
  WriteDatabase(path, records, 7);

  Result<std::unique_ptr<SqliteStore>> store = SqliteStore::Open(path);
  ASSERT_TRUE(store.ok()) << Joined(store.errors());
  Result<std::vector<FlightRecord>> back = store.value()->ReadFlights();
  ASSERT_TRUE(back.ok()) << Joined(back.errors());
  ASSERT_EQ(back.value().size(), records.size());
  // SQLite writes −0.0 as 0 (flight_row.h): what reads back, bit for bit, is +0.0.
  FlightRecord stored_extreme = extreme;
  stored_extreme.lambda_hat = 0.0;
  std::vector<FlightRecord> sorted = records;
  sorted.back() = stored_extreme;
  std::sort(sorted.begin(), sorted.end(), [](const FlightRecord& a, const FlightRecord& b) {
    return FlightKey{a.flight_index, a.arm} < FlightKey{b.flight_index, b.arm};
  });
  for (std::size_t i = 0; i < sorted.size(); ++i) test::ExpectSameRecord(back.value()[i], sorted[i]);
  EXPECT_FALSE(std::signbit(*back.value().back().lambda_hat)) << "SQLite stores -0.0 as 0 (documented)";
  EXPECT_EQ(store.value()->ContentHash().value(), ContentHashOfRecords(records))
      << "the hash of the records and of their database agree, -0.0, infinity and all";

  Result<std::optional<FlightRecord>> one = store.value()->ReadFlight(31, "shc");
  ASSERT_TRUE(one.ok() && one.value().has_value());
  test::ExpectSameRecord(*one.value(), stored_extreme);
  Result<std::optional<FlightRecord>> none = store.value()->ReadFlight(31, "no_ftc");
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none.value().has_value());

  // nullopt is SQL NULL, never 0; the fault-free flight 0 has no detection time.
  EXPECT_EQ(RawQuery(path, "SELECT t_detect_s IS NULL FROM flight WHERE flight_index = 0 AND arm = 'shc'"), "1");
  EXPECT_EQ(RawQuery(path, "SELECT typeof(reference_reachable) FROM flight WHERE flight_index = 0 AND arm = 'shc'"), "null");
  EXPECT_EQ(RawQuery(path, "SELECT reference_reachable FROM flight WHERE flight_index = 3 AND arm = 'shc'"), "0");
  EXPECT_EQ(RawQuery(path, "SELECT outcome FROM flight WHERE flight_index = 7 AND arm = 'shc'"), "collision");
}

TEST(StoreRoundTripTest, NanInAnOptionalIsNullAndInARequiredFieldIsRefused) {
  const std::string dir = shc::test::FreshDirectory("store_nan");
  const std::string path = dir + "/a.sqlite";
  Result<std::unique_ptr<SqliteStore>> store = SqliteStore::Create(path, TestCampaign());
  ASSERT_TRUE(store.ok());
  FlightRecord r = MakeRecord(1);
  r.lambda_hat = std::numeric_limits<double>::quiet_NaN();
  ASSERT_TRUE(store.value()->Write(r).ok());
  FlightRecord bad = MakeRecord(2);
  bad.flight_time_s = std::numeric_limits<double>::quiet_NaN();
  Status refused = store.value()->Write(bad);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(Joined(refused.errors()).find("flight.flight_time_s"), std::string::npos) << Joined(refused.errors());
  ASSERT_TRUE(store.value()->Commit().ok());
  EXPECT_EQ(RawQuery(path, "SELECT lambda_hat IS NULL FROM flight WHERE flight_index = 1"), "1");
  EXPECT_EQ(RawQuery(path, "SELECT COUNT(*) FROM flight"), "1");
  EXPECT_EQ(store.value()->ContentHash().value(), ContentHashOfRecords({r}));
}

TEST(StoreRoundTripTest, DuplicatesAreRefusedAndOnlyCommittedBatchesRemain) {
  const std::string dir = shc::test::FreshDirectory("store_batches");
  const std::string path = dir + "/a.sqlite";
  {
    Result<std::unique_ptr<SqliteStore>> store = SqliteStore::Create(path, TestCampaign());
    ASSERT_TRUE(store.ok());
    SqliteStore& s = *store.value();
    for (int i = 0; i < 5; ++i) ASSERT_TRUE(s.Write(MakeRecord(i)).ok());
    ASSERT_TRUE(s.Commit().ok());
    Status dup = s.Write(MakeRecord(3));
    ASSERT_FALSE(dup.ok());
    EXPECT_NE(Joined(dup.errors()).find("flight 3 (shc) is already stored"), std::string::npos) << Joined(dup.errors());
    ASSERT_TRUE(s.Write(MakeRecord(3, "no_ftc")).ok());
    ASSERT_TRUE(s.Commit().ok());
    for (int i = 5; i < 9; ++i) ASSERT_TRUE(s.Write(MakeRecord(i)).ok());
    // destroyed with an open batch: rolled back, as a crash would
  }
  Result<std::unique_ptr<SqliteStore>> store = SqliteStore::Open(path);
  ASSERT_TRUE(store.ok());
  Result<std::set<FlightKey>> keys = store.value()->CommittedFlights();
  ASSERT_TRUE(keys.ok());
  const std::set<FlightKey> expected = {{0, "shc"}, {1, "shc"}, {2, "shc"}, {3, "shc"}, {4, "shc"}, {3, "no_ftc"}};
  EXPECT_EQ(keys.value(), expected);
}

TEST(StoreRoundTripTest, MemorySinkCommitsWholeBatches) {
  MemorySink sink;
  ASSERT_TRUE(sink.Write(MakeRecord(1)).ok());
  EXPECT_FALSE(sink.Write(MakeRecord(1)).ok());
  ASSERT_TRUE(sink.Commit().ok());
  ASSERT_TRUE(sink.Write(MakeRecord(2)).ok());
  sink.DropStaged();
  EXPECT_EQ(sink.CommittedFlights().value(), (std::set<FlightKey>{{1, "shc"}}));
  EXPECT_EQ(sink.commits(), 1);
}

// ---- views --------------------------------------------------------------------------------------

TEST(StoreViewsTest, MetricsViewsCountTheFlights) {
  const std::string dir = shc::test::FreshDirectory("store_views");
  const std::string path = dir + "/a.sqlite";
  const std::vector<FlightRecord> records = MakeRecords(100);
  WriteDatabase(path, records, 50);
  int faulty = 0, detected = 0, false_alarms = 0, correct = 0, collisions = 0, confusion_01 = 0;
  for (const FlightRecord& r : records) {
    false_alarms += r.false_alarm;
    collisions += r.outcome == FlightOutcome::kCollision;
    if (r.fault_actuator == -1) continue;
    ++faulty;
    detected += r.detected;
    correct += r.isolated_actuator == r.fault_actuator;
    confusion_01 += r.fault_actuator == 0 && r.isolated_actuator == 1;
  }
  EXPECT_EQ(RawQuery(path, "SELECT k || '/' || n FROM v_detection WHERE arm = 'shc'"),
            std::to_string(detected) + "/" + std::to_string(faulty));
  EXPECT_EQ(RawQuery(path, "SELECT missed FROM v_detection"), std::to_string(faulty - detected));
  EXPECT_EQ(RawQuery(path, "SELECT k || '/' || n FROM v_false_alarm"), std::to_string(false_alarms) + "/100");
  EXPECT_EQ(RawQuery(path, "SELECT n_fault_free FROM v_false_alarm"), "20");
  EXPECT_EQ(RawQuery(path, "SELECT k FROM v_isolation"), std::to_string(correct));
  EXPECT_EQ(RawQuery(path, "SELECT n FROM v_outcomes WHERE outcome = 'collision'"), std::to_string(collisions));
  EXPECT_EQ(RawQuery(path, "SELECT SUM(n) FROM v_outcomes"), "100");
  EXPECT_EQ(RawQuery(path, "SELECT n FROM v_isolation_confusion WHERE true_actuator = 0 AND isolated_actuator = 1"),
            confusion_01 == 0 ? "<no row>" : std::to_string(confusion_01));
  EXPECT_EQ(RawQuery(path, "SELECT SUM(n) FROM v_isolation_confusion"), "100");
  EXPECT_EQ(RawQuery(path, "SELECT COUNT(*) FROM v_detection_delay"), std::to_string(detected));
  EXPECT_EQ(RawQuery(path, "SELECT SUM(is_fault_free) FROM v_flight_fdd"), "20");
}

// ---- content hash -------------------------------------------------------------------------------

TEST(ContentHashTest, InvariantToOrderBatchSizeAndWallClock) {
  const std::string dir = shc::test::FreshDirectory("store_hash");
  std::vector<FlightRecord> records = MakeRecords(60, {"shc", "oracle_fdd"});
  const std::string expected = ContentHashOfRecords(records);
  EXPECT_EQ(expected.size(), 16u);

  WriteDatabase(dir + "/in_order.sqlite", records, 1);
  std::vector<FlightRecord> shuffled = records;
  std::mt19937 rng(12345);  // fixed seed: a deterministic permutation
  std::shuffle(shuffled.begin(), shuffled.end(), rng);
  WriteDatabase(dir + "/shuffled.sqlite", shuffled, 17);
  std::vector<FlightRecord> reversed(records.rbegin(), records.rend());
  for (FlightRecord& r : reversed) {
    r.wall_ms *= 3.0;
    r.synthesis_ms += 1.0;
  }
  WriteDatabase(dir + "/reversed_other_wall_clock.sqlite", reversed, 1000);
  EXPECT_EQ(ContentHashOfRecords(shuffled), expected);
  EXPECT_EQ(ContentHashOfRecords(reversed), expected);
  for (const char* name : {"in_order", "shuffled", "reversed_other_wall_clock"}) {
    Result<std::string> h = ContentHash(dir + "/" + name + ".sqlite");
    ASSERT_TRUE(h.ok()) << Joined(h.errors());
    EXPECT_EQ(h.value(), expected) << name;
  }
}

TEST(ContentHashTest, SensitiveToEveryResultField) {
  const std::vector<FlightRecord> records = MakeRecords(10);
  const std::string base = ContentHashOfRecords(records);
  // Each hashed field of flight 6 alone takes another value (EveryFieldSet's, or the default where
  // that is flight 6's): every change gives its own hash. The list is FlightRecord::Visit's.
  const std::vector<FlightColumn>& columns = FlightColumns();
  std::set<std::string> seen = {base};
  std::size_t hashed = 0;
  for (std::size_t k = 0; k < columns.size(); ++k) {
    if (!columns[k].hashed) continue;
    ++hashed;
    std::vector<FlightRecord> changed = records;
    for (const FlightRecord& from : {shc::test::EveryFieldSet(), FlightRecord{}}) {
      if (shc::test::DifferentFields(changed[6], records[6]).empty()) shc::test::CopyField(from, k, &changed[6]);
    }
    ASSERT_EQ(shc::test::DifferentFields(changed[6], records[6]), std::vector<std::string>{columns[k].name});
    const std::string h = ContentHashOfRecords(changed);
    EXPECT_NE(h, base) << columns[k].name;
    seen.insert(h);
  }
  EXPECT_EQ(hashed, 40u) << "the 32 hashed columns of schema version 1 and the 8 safety columns of version 2";
  EXPECT_EQ(seen.size(), hashed + 1) << "every change gives its own hash";

  // NULL is not 0, and a missing row is not an empty one.
  std::vector<FlightRecord> zero = records;
  zero[0].t_detect = 0.0;
  EXPECT_NE(ContentHashOfRecords(zero), base);
  std::vector<FlightRecord> fewer(records.begin(), records.end() - 1);
  EXPECT_NE(ContentHashOfRecords(fewer), base);

  std::vector<FlightRecord> wall = records;
  wall[6].wall_ms = 1e9;
  wall[6].synthesis_ms = 0.0;
  EXPECT_EQ(ContentHashOfRecords(wall), base);
}

// ---- merge --------------------------------------------------------------------------------------

TEST(MergeTest, ThreeShardsMergeToTheSingleDatabaseHash) {
  const std::string dir = shc::test::FreshDirectory("store_merge");
  const std::vector<FlightRecord> records = MakeRecords(90, {"shc", "no_ftc"});
  WriteDatabase(dir + "/single.sqlite", records, 25);
  std::vector<std::vector<FlightRecord>> shards(3);
  for (const FlightRecord& r : records) shards[static_cast<std::size_t>(r.flight_index % 3)].push_back(r);
  std::vector<std::string> inputs;
  for (int i = 0; i < 3; ++i) {
    inputs.push_back(dir + "/shard" + std::to_string(i) + ".sqlite");
    WriteDatabase(inputs.back(), shards[static_cast<std::size_t>(i)], 10);
  }
  // synthesis and lnn_model: the union; the same key in two shards is kept once.
  for (const std::string& in : inputs) {
    ASSERT_EQ(RawExec(in, "INSERT INTO synthesis VALUES ('a0', 0, 5, 0, 1, 'm', 1.5, '{}', '{}', 'now');"
                          "INSERT INTO lnn_model VALUES ('h', '{}');"
                          "INSERT INTO trace VALUES ((SELECT MIN(flight_index) FROM flight), 'shc', 'px_m', 0.0, 1.0)"),
              "");
  }
  const std::string output = dir + "/all.sqlite";
  Result<MergeSummary> merged = Merge(inputs, output);
  ASSERT_TRUE(merged.ok()) << Joined(merged.errors());
  EXPECT_EQ(merged.value().inputs, 3);
  EXPECT_EQ(merged.value().flights, static_cast<std::int64_t>(records.size()));
  const std::string single = ContentHash(dir + "/single.sqlite").value();
  EXPECT_EQ(merged.value().content_hash, single);
  EXPECT_EQ(ContentHash(output).value(), single);
  EXPECT_EQ(RawQuery(output, "SELECT COUNT(*) FROM synthesis"), "1");
  EXPECT_EQ(RawQuery(output, "SELECT COUNT(*) FROM trace"), "3");
  EXPECT_EQ(RawQuery(output, "PRAGMA integrity_check"), "ok");
  EXPECT_EQ(RawQuery(output, "SELECT spec_hash FROM campaign"), TestCampaign().spec_hash);

  // The merged database is a normal store: it opens for writing and resumes.
  Result<std::unique_ptr<SqliteStore>> store = SqliteStore::Open(output);
  ASSERT_TRUE(store.ok()) << Joined(store.errors());
  EXPECT_EQ(store.value()->CommittedFlights().value().size(), records.size());
  for (const auto& f : FilesIn(dir)) EXPECT_EQ(f.find("merge-tmp"), std::string::npos) << f;
}

TEST(MergeTest, RefusesMismatchedCampaignsAndLeavesNoOutput) {
  const std::string dir = shc::test::FreshDirectory("store_merge_mismatch");
  WriteDatabase(dir + "/a.sqlite", MakeRecords(4), 10);
  CampaignInfo other = TestCampaign();
  other.spec_hash = "ffffffffffffffff";
  other.lnn_hash = "0000000000000000";
  std::vector<FlightRecord> b_records;
  for (int i = 4; i < 8; ++i) b_records.push_back(MakeRecord(i));
  WriteDatabase(dir + "/b.sqlite", b_records, 10, other);
  CampaignInfo engine = TestCampaign();
  engine.engine_version = "9.9.9";
  WriteDatabase(dir + "/c.sqlite", {MakeRecord(9)}, 10, engine);
  const std::vector<std::string> before = FilesIn(dir);

  Result<MergeSummary> merged = Merge({dir + "/a.sqlite", dir + "/b.sqlite", dir + "/c.sqlite"}, dir + "/all.sqlite");
  ASSERT_FALSE(merged.ok());
  const std::string message = Joined(merged.errors());
  EXPECT_NE(message.find(dir + "/b.sqlite: campaign.spec_hash: differs from " + dir + "/a.sqlite"), std::string::npos) << message;
  EXPECT_NE(message.find(dir + "/b.sqlite: campaign.lnn_hash"), std::string::npos) << message;
  EXPECT_NE(message.find(dir + "/c.sqlite: campaign.engine_version"), std::string::npos) << message;
  EXPECT_EQ(message.find("model_hash"), std::string::npos) << message;
  EXPECT_EQ(FilesIn(dir), before);
}

TEST(MergeTest, RefusesDuplicateFlightsAndLeavesNoOutput) {
  const std::string dir = shc::test::FreshDirectory("store_merge_dup");
  WriteDatabase(dir + "/a.sqlite", MakeRecords(10), 10);
  std::vector<FlightRecord> b_records;
  for (int i = 8; i < 20; ++i) b_records.push_back(MakeRecord(i));
  WriteDatabase(dir + "/b.sqlite", b_records, 10);
  const std::vector<std::string> before = FilesIn(dir);
  Result<MergeSummary> merged = Merge({dir + "/a.sqlite", dir + "/b.sqlite"}, dir + "/all.sqlite");
  ASSERT_FALSE(merged.ok());
  const std::string message = Joined(merged.errors());
  EXPECT_NE(message.find(dir + "/b.sqlite: flight: flight 8 (shc) is also in " + dir + "/a.sqlite"), std::string::npos)
      << message;
  EXPECT_NE(message.find("flight 9 (shc)"), std::string::npos) << message;
  EXPECT_EQ(FilesIn(dir), before);

  // The same file twice, an existing output and a bad input are refused too, all at once.
  std::ofstream(dir + "/junk.sqlite") << "not a database at all, but long enough to have a header.............";
  merged = Merge({dir + "/a.sqlite", dir + "/a.sqlite", dir + "/junk.sqlite", dir + "/missing.sqlite"}, dir + "/b.sqlite");
  ASSERT_FALSE(merged.ok());
  const std::string all = Joined(merged.errors());
  EXPECT_NE(all.find("is given twice"), std::string::npos) << all;
  EXPECT_NE(all.find(dir + "/b.sqlite: -o: already exists"), std::string::npos) << all;
  EXPECT_NE(all.find(dir + "/junk.sqlite: not an shc results database"), std::string::npos) << all;
  EXPECT_NE(all.find(dir + "/missing.sqlite: no such file"), std::string::npos) << all;
  EXPECT_FALSE(Merge({}, dir + "/x.sqlite").ok());
}

// ---- the synthesis table as the controller library's store -------------------------------------

control::LibraryEntry TestEntry(const std::string& key, double objective_offset) {
  control::LibraryEntry e;
  e.key = key;
  e.bucket = control::DesignRequest{1, 0.35, -0.05, 1.25};
  e.obstacle_active = true;
  e.saturation_levels = VectorXd::Constant(5, 0.6);
  e.result.outcome = control::AntiWindupOutcome::kSuccess;
  e.result.eta = 1.0 / 3.0 + objective_offset;
  e.result.objective = e.result.eta;
  e.result.K = MatrixXd::Constant(5, 18, std::nextafter(0.1, 1.0));
  e.result.P = MatrixXd::Identity(18, 18) * (2.0 / 3.0);
  e.result.certificate.block_names = {"decrease", "inclusion"};
  e.result.certificate.block_margins = {1e-14, 0.0117};
  return e;
}

TEST(SynthesisStoreTest, SavedDesignsLoadByKeyOnceAndReadOnlyWritesNothing) {
  const std::string dir = shc::test::FreshDirectory("store_synthesis");
  const std::string db = dir + "/c.sqlite";
  WriteDatabase(db, MakeRecords(3, {"shc"}), 10);
  const std::string key = "model=03a5c0562207937f;setup=x;actuator=right;lambda=0.3500;bias=-0.0500;clearance=1.2500";
  {
    Result<std::unique_ptr<SqliteControllerStore>> store = SqliteControllerStore::Open(db, false);
    ASSERT_TRUE(store.ok()) << Joined(store.errors());
    EXPECT_FALSE(store.value()->Load(key).has_value());
    const control::LibraryEntry entry = TestEntry(key, 0.0);
    store.value()->Save(entry, control::SerializeEntry(entry));
    // The first design of a key wins (a second process solving the same key stores nothing).
    const control::LibraryEntry other = TestEntry(key, 1.0);
    store.value()->Save(other, control::SerializeEntry(other));
    EXPECT_EQ(store.value()->error(), "");
    EXPECT_EQ(store.value()->Rows().value(), 1);
    const std::optional<std::string> text = store.value()->Load(key);
    ASSERT_TRUE(text.has_value());
    EXPECT_EQ(*text, control::SerializeEntry(entry));
    const std::optional<control::LibraryEntry> parsed = control::ParseEntry(*text);
    ASSERT_TRUE(parsed.has_value());
    EXPECT_EQ(parsed->result.K, entry.result.K);  // bit for bit
    EXPECT_EQ(parsed->result.eta, entry.result.eta);
  }
  // The columns say what the design is, for a sqlite3 user.
  EXPECT_EQ(RawQuery(db, "SELECT actuator || ' ' || lambda_bucket || ' ' || bias_bucket || ' ' || "
                         "clearance_bucket || ' ' || model_hash FROM synthesis"),
            "1 3500 -500 12500 03a5c0562207937f");
  EXPECT_EQ(RawQuery(db, "SELECT objective FROM synthesis"), "0.333333333333333");
  EXPECT_EQ(RawQuery(db, "SELECT json_extract(margins_json, '$.block_margins[1]') FROM synthesis"), "0.0117");

  Result<std::unique_ptr<SqliteControllerStore>> reader = SqliteControllerStore::Open(db, true);
  ASSERT_TRUE(reader.ok()) << Joined(reader.errors());
  EXPECT_TRUE(reader.value()->Load(key).has_value());
  const control::LibraryEntry fresh = TestEntry(key + "x", 0.0);
  reader.value()->Save(fresh, control::SerializeEntry(fresh));
  EXPECT_EQ(reader.value()->Rows().value(), 1);
  EXPECT_EQ(reader.value()->error(), "");

  // Not a results database: the same refusal as the flight store, naming the file.
  Result<std::unique_ptr<SqliteControllerStore>> missing = SqliteControllerStore::Open(dir + "/none.sqlite", true);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(Joined(missing.errors()).find("none.sqlite"), std::string::npos);
}

}  // namespace
}  // namespace shc::campaign
