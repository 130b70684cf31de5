// End-to-end: `shc campaign check | run`, `shc fly`, `shc replay` — malformed specs (exit 2, key
// and line named, no database), determinism over thread counts and shard splits (content hash),
// kill -9 followed by --resume, and replay of stored flights.

#include <sqlite3.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <tuple>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/background.h"
#include "tests/support/cli_db.h"
#include "tests/support/run_command.h"

namespace shc {
namespace {

const std::string kShc = SHC_CLI;
const std::string kModel = std::string(SHC_SOURCE_DIR) + "/campaigns/models/xcell60.toml";

// A small campaign: 4 s flights (tens of ms each), every actuator, a fault-free stratum.
std::string SmallSpec(int flights, const std::string& extra = "") {
  return "[campaign]\nname = \"small\"\nseed = 4242\nflights = " + std::to_string(flights) +
         "\ndesign = \"lhs\"\narms = [\"shc\", \"no_ftc\"]\nduration_s = 4.0\nmodel = \"" + kModel +
         "\"\n[fault]\nfault_free_share = 0.2\n"
         "actuator = { dist = \"choice\", values = [\"left\", \"right\", \"back\", \"tail\"] }\n"
         "time_s = { dist = \"uniform\", min = 0.5, max = 3.0 }\n"
         "lambda = { dist = \"uniform\", min = 0.2, max = 1.0 }\n"
         "bias = { dist = \"uniform\", min = -0.1, max = 0.1 }\n"
         "[initial]\nposition_offset_m = { dist = \"normal\", mean = 0.0, sd = 0.05 }\n" + extra;
}

std::string Hash(const std::string& db) { return test::CliContentHash(kShc, db); }

std::int64_t Count(const std::string& db, const std::string& sql) { return test::QueryInt(db, sql); }

// ---- malformed specs ---------------------------------------------------------------------------

// The base spec, one setting per line, so a case names the line it breaks.
std::vector<std::string> BaseLines() {
  return {"[campaign]",                     // 1
          "name = \"bad\"",                 // 2
          "seed = 1",                       // 3
          "flights = 4",                    // 4
          "design = \"mc\"",                // 5
          "arms = [\"shc\"]",               // 6
          "duration_s = 4.0",               // 7
          "model = \"" + kModel + "\"",     // 8
          "[fault]",                        // 9
          "fault_free_share = 0.1",         // 10
          "actuator = \"left\"",            // 11
          "kind = \"abrupt\"",              // 12
          "time_s = 2.0",                   // 13
          "lambda = 0.6",                   // 14
          "bias = 0.0",                     // 15
          "[traces]",                       // 16
          "policy = \"none\""};             // 17
}

struct BadCase {
  const char* name;
  int line;              // line replaced (1-based); 0: `text` appended at the end
  std::string text;
  std::string key;       // must appear in the message ("" for a TOML syntax error)
  int expected_line;     // must appear as ":<line>:" in the message
};

std::vector<BadCase> BadCases() {
  return {
      {"unknown_key", 5, "desgin = \"mc\"", "campaign.desgin", 5},
      {"unknown_section", 0, "[extra]\nx = 1", "extra", 18},
      {"seed_wrong_type", 3, "seed = \"one\"", "campaign.seed", 3},
      {"seed_negative", 3, "seed = -1", "campaign.seed", 3},
      {"flights_zero", 4, "flights = 0", "campaign.flights", 4},
      {"flights_float", 4, "flights = 2.5", "campaign.flights", 4},
      {"unknown_design", 5, "design = \"grid\"", "campaign.design", 5},
      {"arms_empty", 6, "arms = []", "campaign.arms", 6},
      {"unknown_arm", 6, "arms = [\"shc\", \"magic\"]", "campaign.arms[1]", 6},
      {"duplicate_arm", 6, "arms = [\"shc\", \"shc\"]", "campaign.arms[1]", 6},
      {"duration_negative", 7, "duration_s = -4.0", "campaign.duration_s", 7},
      {"duration_string", 7, "duration_s = \"4\"", "campaign.duration_s", 7},
      {"bad_model_path", 8, "model = \"nope/missing.toml\"", "campaign.model", 8},
      {"missing_name", 2, "# no name", "campaign.name", 1},
      {"fault_free_share_above_1", 10, "fault_free_share = 1.5", "fault.fault_free_share", 10},
      {"unknown_actuator", 11, "actuator = \"rotor_speed\"", "fault.actuator", 11},
      {"empty_actuator_list", 11, "actuator = { dist = \"choice\", values = [] }", "fault.actuator.values", 11},
      {"choice_negative_weight", 11,
       "actuator = { dist = \"choice\", values = [\"left\", \"right\"], weights = [1, -1] }",
       "fault.actuator.weights", 11},
      {"choice_weight_count", 11, "actuator = { dist = \"choice\", values = [\"left\", \"right\"], weights = [1] }",
       "fault.actuator.weights", 11},
      {"unknown_kind", 12, "kind = \"explode\"", "fault.kind", 12},
      {"negative_time", 13, "time_s = -1.0", "fault.time_s", 13},
      {"time_beyond_duration", 13, "time_s = { dist = \"uniform\", min = 1.0, max = 10.0 }", "fault.time_s", 13},
      {"lambda_above_1", 14, "lambda = 1.2", "fault.lambda", 14},
      {"lambda_uniform_above_1", 14, "lambda = { dist = \"uniform\", min = 0.2, max = 1.5 }", "fault.lambda", 14},
      {"lambda_unbounded_normal", 14, "lambda = { dist = \"normal\", mean = 0.5, sd = 0.1 }", "fault.lambda", 14},
      {"unknown_dist", 14, "lambda = { dist = \"beta\", a = 1 }", "fault.lambda.dist", 14},
      {"uniform_min_above_max", 14, "lambda = { dist = \"uniform\", min = 0.8, max = 0.2 }", "fault.lambda.min", 14},
      {"missing_sd", 14, "lambda = { dist = \"truncated_normal\", mean = 0.5, min = 0.0, max = 1.0 }",
       "fault.lambda.sd", 14},
      {"unknown_dist_key", 14, "lambda = { dist = \"uniform\", min = 0.2, max = 0.9, mode = 0.5 }",
       "fault.lambda.mode", 14},
      {"broken_toml", 14, "lambda = = 0.6", "", 14},
      {"bias_out_of_range", 15, "bias = 2.0", "fault.bias", 15},
      {"hard_over_not_a_side", 15, "hard_over_position = 0.5", "fault.hard_over_position", 15},
      {"unknown_trace_policy", 17, "policy = \"some\"", "traces.policy", 17},
      {"trace_every_zero", 0, "every = 0", "traces.every", 18},
      {"path_node_not_3d", 0, "[scene]\npath = [[0.0, 0.0]]", "scene.path[0]", 19},
      {"obstacle_negative_radius", 0, "[scene]\nobstacles = [{ center = [1.0, 1.0, 1.0], radius_m = -1.0 }]",
       "scene.obstacles[0].radius_m", 19},
      {"noise_scale_negative", 0, "[noise]\nscale = -1.0", "noise.scale", 19},
      {"fdd_persistence_zero", 0, "[fdd]\npersistence = 0", "fdd.persistence", 19},
      {"section_not_a_table", 0, "noise = 3", "traces.noise", 18},
  };
}

std::string SpecWith(const BadCase& c) {
  std::vector<std::string> lines = BaseLines();
  if (c.line > 0) lines[static_cast<std::size_t>(c.line - 1)] = c.text;
  std::string text;
  for (const std::string& l : lines) text += l + "\n";
  if (c.line == 0) text += c.text + "\n";
  return text;
}

TEST(CampaignCliTest, TheBaseOfTheMalformedSpecsIsValid) {
  const std::string dir = test::FreshDirectory("campaign_base");
  BadCase none{"none", 0, "", "", 0};
  test::WriteFile(dir + "/spec.toml", SpecWith(none));
  const test::CommandResult r = test::Run(kShc + " campaign check " + dir + "/spec.toml");
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST(CampaignCliTest, MalformedSpecsExitTwoNamingKeyAndLineAndWriteNoDatabase) {
  const std::vector<BadCase> cases = BadCases();
  ASSERT_GE(cases.size(), 30u);
  const std::string dir = test::FreshDirectory("campaign_bad");
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string spec = dir + "/" + c.name + ".toml";
    const std::string db = dir + "/" + c.name + ".sqlite";
    test::WriteFile(spec, SpecWith(c));
    const test::CommandResult r = test::Run(kShc + " campaign run " + spec + " --db " + db);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(spec + ":" + std::to_string(c.expected_line) + ":"), std::string::npos)
        << "expected line " << c.expected_line << " in: " << r.err;
    if (!c.key.empty()) {
      EXPECT_NE(r.err.find(c.key), std::string::npos) << r.err;
    }
    EXPECT_FALSE(std::filesystem::exists(db));
    EXPECT_FALSE(std::filesystem::exists(db + "-wal"));
    EXPECT_FALSE(std::filesystem::exists(db + "-journal"));
  }
}

TEST(CampaignCliTest, EveryErrorOfASpecIsReportedAtOnce) {
  const std::string dir = test::FreshDirectory("campaign_all_errors");
  std::string text = SpecWith(BadCase{"", 3, "seed = -1", "", 0});
  text.replace(text.find("lambda = 0.6"), 12, "lambda = 1.5");
  text += "colour = \"red\"\n";
  test::WriteFile(dir + "/spec.toml", text);
  const test::CommandResult r = test::Run(kShc + " campaign check " + dir + "/spec.toml");
  EXPECT_EQ(r.exit_code, 2);
  for (const char* key : {"campaign.seed", "fault.lambda", "traces.colour"}) {
    EXPECT_NE(r.err.find(key), std::string::npos) << key << " in " << r.err;
  }
}

TEST(CampaignCliTest, BadCommandLineValuesExitTwoWithoutDatabase) {
  const std::string dir = test::FreshDirectory("campaign_bad_cli");
  test::WriteFile(dir + "/spec.toml", SmallSpec(6));
  for (const char* args : {"--shard 4/3", "--shard 0/3", "--shard x", "--limit 7", "--limit -1", "--threads -2"}) {
    const test::CommandResult r =
        test::Run(kShc + " campaign run " + dir + "/spec.toml --db " + dir + "/out.sqlite " + args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir + "/out.sqlite")) << args;
  }
}

TEST(CampaignCliTest, CheckPrintsTheResolvedSpecWithDefaults) {
  const std::string dir = test::FreshDirectory("campaign_check");
  test::WriteFile(dir + "/spec.toml", SmallSpec(6));
  const test::CommandResult r = test::Run(kShc + " campaign check " + dir + "/spec.toml");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["resolved"]["fdd"]["persistence"], 3);               // default
  EXPECT_EQ(j["resolved"]["traces"]["policy"], "none");            // default
  EXPECT_EQ(j["resolved"]["fault"]["kind"]["values"][0], "abrupt");  // default
  EXPECT_EQ(j["spec_hash"].get<std::string>().size(), 16u);
}

// ---- determinism ---------------------------------------------------------------------------------

TEST(CampaignCliTest, SameContentHashForOneTwoFourThreadsAndMergedShards) {
  const std::string dir = test::FreshDirectory("campaign_determinism");
  test::WriteFile(dir + "/spec.toml", SmallSpec(12));
  std::string reference;
  for (int threads : {1, 2, 4}) {
    const std::string db = dir + "/t" + std::to_string(threads) + ".sqlite";
    const test::CommandResult r =
        test::Run(kShc + " campaign run " + dir + "/spec.toml --db " + db + " --threads " + std::to_string(threads));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM flight"), 24);
    const std::string hash = Hash(db);
    if (reference.empty()) reference = hash;
    EXPECT_EQ(hash, reference) << threads << " threads";
  }
  std::string shards;
  for (int i = 1; i <= 3; ++i) {
    const std::string db = dir + "/s" + std::to_string(i) + ".sqlite";
    const test::CommandResult r = test::Run(kShc + " campaign run " + dir + "/spec.toml --db " + db +
                                            " --threads 2 --shard " + std::to_string(i) + "/3");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM flight WHERE flight_index % 3 <> " + std::to_string(i - 1)), 0);
    shards += " " + db;
  }
  const test::CommandResult merged = test::Run(kShc + " campaign merge" + shards + " -o " + dir + "/all.sqlite");
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  EXPECT_EQ(Hash(dir + "/all.sqlite"), reference);
}

TEST(CampaignCliTest, LimitRunsTheFirstFlightsAndResumeCompletesThem) {
  const std::string dir = test::FreshDirectory("campaign_limit");
  test::WriteFile(dir + "/spec.toml", SmallSpec(8));
  const std::string db = dir + "/out.sqlite";
  ASSERT_EQ(test::Run(kShc + " campaign run " + dir + "/spec.toml --db " + db + " --limit 3").exit_code, 0);
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM flight"), 6);
  EXPECT_EQ(Count(db, "SELECT MAX(flight_index) FROM flight"), 2);
  // Without --resume an existing database is refused.
  EXPECT_EQ(test::Run(kShc + " campaign run " + dir + "/spec.toml --db " + db).exit_code, 2);
  ASSERT_EQ(test::Run(kShc + " campaign run " + dir + "/spec.toml --db " + db + " --resume").exit_code, 0);
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM flight"), 16);
  // A database of another campaign is refused on --resume.
  test::WriteFile(dir + "/other.toml", SmallSpec(9));
  EXPECT_EQ(test::Run(kShc + " campaign run " + dir + "/other.toml --db " + db + " --resume").exit_code, 2);
}

// Each kill lands at an observed event, a committed row count drawn at random, never after a fixed
// sleep: on a loaded machine a sleep can end before the database exists or after the run finished.
TEST(CampaignCliTest, ThreeKillsAtRandomMomentsThenResumeGiveTheUninterruptedHash) {
  const std::string dir = test::FreshDirectory("campaign_kill");
  constexpr int kFlights = 160;  // 320 rows; the three kills land by row 180 at the latest
  test::WriteFile(dir + "/spec.toml", SmallSpec(kFlights));
  const std::string spec = dir + "/spec.toml";
  ASSERT_EQ(test::Run(kShc + " campaign run " + spec + " --db " + dir + "/ref.sqlite --threads 2").exit_code, 0);
  const std::string reference = Hash(dir + "/ref.sqlite");

  const std::string db = dir + "/killed.sqlite";
  std::mt19937 rng(20240501);  // seeded: the same kill moments on every run of the test
  std::uniform_int_distribution<int> more_rows(1, 60);
  std::int64_t rows = 0;
  for (int kill = 0; kill < 3; ++kill) {
    const std::int64_t target = rows + more_rows(rng);
    // --resume on a missing database creates it, so every attempt can use it.
    test::Background run(kShc + " campaign run " + spec + " --db " + db + " --threads 2 --batch-rows 4 --resume",
                         dir, "kill" + std::to_string(kill));
    ASSERT_TRUE(test::WaitFor([&] { return test::CommittedFlightRows(db) >= target || run.Finished(); }))
        << "kill " << kill << ": " << target << " rows never committed";
    ASSERT_FALSE(run.Finished()) << "kill " << kill << ": the run ended before " << target << " rows: " << run.Stderr();
    run.Signal(SIGKILL);
    EXPECT_EQ(run.Wait(), 128 + SIGKILL);
    rows = Count(db, "SELECT COUNT(*) FROM flight");
    EXPECT_GE(rows, target) << "kill " << kill;
    EXPECT_LT(rows, 2 * kFlights) << "kill " << kill << " landed after the last row";
  }
  const test::CommandResult resumed = test::Run(kShc + " campaign run " + spec + " --db " + db + " --resume");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM flight"), 2 * kFlights);
  EXPECT_EQ(Count(db, "SELECT COUNT(DISTINCT flight_index || '/' || arm) FROM flight"), 2 * kFlights);
  EXPECT_EQ(Hash(db), reference);
}

// SIGINT once 8 rows are committed (an event, not a sleep): the run commits what finished, exits
// 130 within a few seconds and names --resume; it never "finishes first" (240 rows to fly).
TEST(CampaignCliTest, SigintCommitsAndExits130WithAResumeHint) {
  const std::string dir = test::FreshDirectory("campaign_sigint");
  constexpr int kFlights = 120;
  test::WriteFile(dir + "/spec.toml", SmallSpec(kFlights));
  const std::string db = dir + "/out.sqlite";
  const std::string command = kShc + " campaign run " + dir + "/spec.toml --db " + db + " --threads 2";
  test::Background run(command + " --batch-rows 4", dir, "sigint");
  ASSERT_TRUE(test::WaitFor([&] { return test::CommittedFlightRows(db) >= 8 || run.Finished(); }));
  ASSERT_FALSE(run.Finished()) << "the run ended before 8 rows were committed: " << run.Stderr();
  const test::Background::Stopped stopped = run.SignalAndWait(SIGINT);
  EXPECT_EQ(stopped.code, 130) << run.Stderr();
  EXPECT_LT(stopped.seconds, 3.0) << "SIGINT honoured only after " << stopped.seconds << " s";
  EXPECT_NE(run.Stderr().find("--resume"), std::string::npos) << run.Stderr();
  const std::int64_t rows = Count(db, "SELECT COUNT(*) FROM flight");
  EXPECT_GE(rows, 8);
  EXPECT_LT(rows, 2 * kFlights);
  ASSERT_EQ(test::Run(command + " --resume").exit_code, 0);
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM flight"), 2 * kFlights);
}

TEST(CampaignCliTest, ReplayOfTwentyRandomFlightsMatchesTheirRows) {
  const std::string dir = test::FreshDirectory("campaign_replay");
  test::WriteFile(dir + "/spec.toml", SmallSpec(16, "[traces]\npolicy = \"first\"\nfirst = 2\nevery = 10\n"));
  const std::string db = dir + "/out.sqlite";
  ASSERT_EQ(test::Run(kShc + " campaign run " + dir + "/spec.toml --db " + db + " --threads 2").exit_code, 0);
  EXPECT_GT(Count(db, "SELECT COUNT(*) FROM trace"), 0);
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM trace WHERE flight_index >= 2"), 0);
  std::mt19937 rng(17);
  std::uniform_int_distribution<int> flight(0, 15), arm(0, 1);
  for (int k = 0; k < 20; ++k) {
    const int i = flight(rng);
    const char* a = arm(rng) == 0 ? "shc" : "no_ftc";
    const test::CommandResult r =
        test::Run(kShc + " replay " + db + " --flight " + std::to_string(i) + " --arm " + a + " --json");
    EXPECT_EQ(r.exit_code, 0) << "flight " << i << " " << a << ": " << r.out << r.err;
    if (r.exit_code == 0) {
      EXPECT_TRUE(nlohmann::json::parse(r.out)["match"].get<bool>());
    }
  }
  // A row altered in the database no longer matches.
  sqlite3* handle = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &handle), SQLITE_OK);
  sqlite3_exec(handle, "UPDATE flight SET max_tracking_error_m = max_tracking_error_m + 1e-9 WHERE flight_index = 3",
               nullptr, nullptr, nullptr);
  sqlite3_close(handle);
  EXPECT_EQ(test::Run(kShc + " replay " + db + " --flight 3 --arm shc").exit_code, 1);
}

// lmi mode: every design the campaign solved is in the synthesis table once; a resumed run and a
// replay fly with the stored designs (no solve: synthesis_ms 0) and give the same bits.
TEST(CampaignCliTest, LmiDesignsArePersistedAndReusedByResumeAndReplay) {
  const std::string dir = test::FreshDirectory("campaign_lmi_store");
  test::WriteFile(dir + "/spec.toml", SmallSpec(6, "[controller]\nmode = \"lmi\"\n"));
  const std::string db = dir + "/out.sqlite";
  const test::CommandResult run = test::Run(kShc + " campaign run " + dir + "/spec.toml --db " + db + " --threads 2");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::string reference = Hash(db);
  const std::int64_t designs = Count(db, "SELECT COUNT(*) FROM synthesis");
  EXPECT_GE(Count(db, "SELECT COUNT(*) FROM synthesis WHERE actuator = -1"), 1);  // the healthy design
  EXPECT_GE(Count(db, "SELECT COUNT(*) FROM synthesis WHERE actuator >= 0"), 1)   // some post-fault design
      << "the spec should reconfigure at least one flight";
  EXPECT_GT(Count(db, "SELECT COUNT(*) FROM flight WHERE synthesis_ms > 0"), 0);

  // Lose the second half of the flights, as a crash would, and resume: the designs come from the table.
  sqlite3* handle = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &handle), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(handle, "DELETE FROM flight WHERE flight_index >= 3", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(handle);
  const test::CommandResult resumed =
      test::Run(kShc + " campaign run " + dir + "/spec.toml --db " + db + " --threads 2 --resume");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(Hash(db), reference);
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM flight WHERE flight_index >= 3 AND synthesis_ms > 0"), 0);
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM synthesis"), designs);

  for (int i = 0; i < 6; ++i) {
    for (const char* arm : {"shc", "no_ftc"}) {
      const test::CommandResult r = test::Run(kShc + " replay " + db + " --flight " + std::to_string(i) + " --arm " +
                                              arm + " --json");
      ASSERT_EQ(r.exit_code, 0) << "flight " << i << " " << arm << ": " << r.out << r.err;
      EXPECT_EQ(nlohmann::json::parse(r.out)["replayed"]["synthesis_ms"].get<double>(), 0.0);
    }
  }
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM synthesis"), designs);  // replay writes nothing
}

// The LMI designs of a campaign are a function of their bucket alone, in any process: four cold
// runs of the first 20 envelope flights, started together (different heap layouts and timings),
// solve the same designs to the last bit and fly the same flights. Under ATLAS (LD_PRELOAD of its
// libblas/liblapack) this fails: two trials gave 3 and 2 distinct hashes in 4 runs, from objectives
// that differ in the 9th digit (CMakeLists.txt, docs/lmi.md); at 12 flights it did not show.
TEST(CampaignCliTest, LmiDesignsAreIdenticalInEveryProcess) {
  constexpr int kRuns = 4;
  const std::string dir = test::FreshDirectory("campaign_lmi_processes");
  const std::string spec = std::string(SHC_SOURCE_DIR) + "/campaigns/envelope.toml";
  std::string command = "(";
  for (int k = 0; k < kRuns; ++k) {
    command += kShc + " campaign run " + spec + " --limit 20 --threads 1 --db " + dir + "/run" + std::to_string(k) +
               ".sqlite > /dev/null 2>&1 & ";
  }
  command += "wait)";
  ASSERT_EQ(test::Run(command).exit_code, 0);
  auto designs = [](const std::string& db) {
    sqlite3* handle = nullptr;
    EXPECT_EQ(sqlite3_open_v2(db.c_str(), &handle, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK) << db;
    std::string rows;
    sqlite3_stmt* stmt = nullptr;
    sqlite3_prepare_v2(handle, "SELECT key, quote(objective), margins_json FROM synthesis ORDER BY key", -1, &stmt,
                       nullptr);
    while (sqlite3_step(stmt) == SQLITE_ROW) {
      for (int c = 0; c < 3; ++c) rows += std::string(reinterpret_cast<const char*>(sqlite3_column_text(stmt, c))) + "|";
      rows += "\n";
    }
    sqlite3_finalize(stmt);
    sqlite3_close(handle);
    return rows;
  };
  const std::string first = designs(dir + "/run0.sqlite");
  EXPECT_GE(Count(dir + "/run0.sqlite", "SELECT COUNT(*) FROM synthesis WHERE actuator >= 0"), 3) << first;
  EXPECT_EQ(Count(dir + "/run0.sqlite", "SELECT COUNT(*) FROM flight"), 60);  // 20 flights x 3 arms
  for (int k = 1; k < kRuns; ++k) {
    const std::string db = dir + "/run" + std::to_string(k) + ".sqlite";
    EXPECT_EQ(designs(db), first) << "run " << k;
    EXPECT_EQ(Hash(db), Hash(dir + "/run0.sqlite")) << "run " << k;
  }
}

// `shc synth SPEC --library --db FILE` precomputes designs into the campaign's database; a second
// call and the campaign run (--resume) load them instead of solving.
TEST(CampaignCliTest, SynthLibraryPrecomputesIntoTheCampaignDatabase) {
  const std::string dir = test::FreshDirectory("campaign_synth_library");
  test::WriteFile(dir + "/spec.toml", SmallSpec(4, "[controller]\nmode = \"lmi\"\n"));
  const std::string db = dir + "/out.sqlite";
  const std::string synth = kShc + " synth " + dir + "/spec.toml --library --lambda-min 0.95 --json --db " + db;
  const test::CommandResult first = test::Run(synth);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const nlohmann::json j = nlohmann::json::parse(first.out);
  EXPECT_EQ(j["num_solves"].get<int>(), 5);  // healthy + four actuators at λ = 0.95
  EXPECT_EQ(j["stored_designs"].get<int>(), 5);
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM synthesis"), 5);
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM synthesis WHERE lambda_bucket = 9500"), 4);
  const nlohmann::json again = nlohmann::json::parse(test::Run(synth).out);
  EXPECT_EQ(again["num_solves"].get<int>(), 0);
  EXPECT_EQ(again["num_loads"].get<int>(), 5);
  // The campaign continues the database it made.
  const test::CommandResult run = test::Run(kShc + " campaign run " + dir + "/spec.toml --db " + db + " --resume");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM flight"), 8);
  // One design: every matrix the issue names, with its shape (18 states: 14 plant + 4 integrators).
  const test::CommandResult one = test::Run(kShc + " synth " + dir + "/spec.toml --fault left:0.6 --json");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const nlohmann::json d = nlohmann::json::parse(one.out);
  EXPECT_EQ(d["outcome"], "success");
  const std::vector<std::tuple<std::string, std::size_t, std::size_t>> shapes = {
      {"Ad_ext", 18, 18}, {"Bd_ext", 18, 5}, {"K", 5, 18}, {"G", 5, 18}, {"Ec", 4, 5},
      {"P", 18, 18}, {"Qr", 4, 4}, {"lqr_K", 5, 18}};
  for (const auto& [name, rows, cols] : shapes) {
    ASSERT_TRUE(d.contains(name)) << name;
    EXPECT_EQ(d[name].size(), rows) << name;
    EXPECT_EQ(d[name][0].size(), cols) << name;
  }
  EXPECT_GT(d["objective"].get<double>(), 0.0);
  EXPECT_LT(d["certificate"]["spectral_radius"].get<double>(), 1.0);
  EXPECT_EQ(d["certificate"]["sampled_violations"].get<int>(), 0);
  EXPECT_EQ(d["bucket"]["effectiveness"].get<double>(), 0.6);
  // Misuse: --db without a spec, a spec and --model, another campaign's database; nothing created.
  EXPECT_EQ(test::Run(kShc + " synth --db " + dir + "/new.sqlite").exit_code, 2);
  EXPECT_EQ(test::Run(kShc + " synth " + dir + "/spec.toml --model " + kModel + " --db " + dir + "/new.sqlite").exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(dir + "/new.sqlite"));
  test::WriteFile(dir + "/other.toml", SmallSpec(5, "[controller]\nmode = \"lmi\"\n"));
  const test::CommandResult other = test::Run(kShc + " synth " + dir + "/other.toml --db " + db);
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_NE(other.err.find("not the same campaign"), std::string::npos) << other.err;
}

TEST(CampaignCliTest, FlyPrintsTheRecordAndHonoursFaultOverride) {
  const std::string dir = test::FreshDirectory("campaign_fly");
  test::WriteFile(dir + "/spec.toml", SmallSpec(4));
  const test::CommandResult r =
      test::Run(kShc + " fly " + dir + "/spec.toml --fault left:0.6@1.5 --json --trace " + dir + "/t.csv");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["fault_actuator"], "left");
  EXPECT_EQ(j["fault_lambda"], 0.6);
  EXPECT_EQ(j["t_fault_s"], 1.5);
  EXPECT_EQ(j["parameters_json"]["sampled"], j["parameters_json"]["applied"]);
  EXPECT_EQ(j["parameters_json"]["applied"]["actuator"], j["fault_actuator"]);
  EXPECT_TRUE(std::filesystem::exists(dir + "/t.csv"));
  const test::CommandResult none = test::Run(kShc + " fly " + dir + "/spec.toml --fault none --json");
  ASSERT_EQ(none.exit_code, 0) << none.err;
  EXPECT_EQ(nlohmann::json::parse(none.out)["fault_actuator"], "none");
  EXPECT_TRUE(nlohmann::json::parse(none.out)["t_fault_s"].is_null());
  EXPECT_EQ(test::Run(kShc + " fly " + dir + "/spec.toml --fault left:1.6@1").exit_code, 2);
  EXPECT_EQ(test::Run(kShc + " fly " + dir + "/spec.toml --arm magic").exit_code, 2);
}

}  // namespace
}  // namespace shc
