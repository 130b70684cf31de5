// End-to-end: the adaptive campaign commands (docs/adaptive.md): `campaign run --until` and the
// [stopping] table (the stop point independent of the thread count), `campaign search` (the same
// search for any thread count, a replayable worst case at least as bad as 500 Monte Carlo
// flights), and their bad input (exit 2 naming the key, nothing written).

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include <sqlite3.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/cli_db.h"
#include "tests/support/run_command.h"

namespace shc {
namespace {

const std::string kShc = SHC_CLI;
const std::string kModel = std::string(SHC_SOURCE_DIR) + "/campaigns/models/xcell60.toml";

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

// 4 s flights with a fault on the left servo of λ in [0.1, 0.9]: some flights fail.
std::string SmallSpec(int flights, const std::string& extra = "") {
  return "[campaign]\nname = \"adaptive\"\nseed = 77\nflights = " + std::to_string(flights) +
         "\ndesign = \"mc\"\narms = [\"shc\", \"no_ftc\"]\nduration_s = 4.0\nmodel = \"" + kModel +
         "\"\n[fault]\nactuator = \"left\"\ntime_s = { dist = \"uniform\", min = 0.5, max = 2.0 }\n"
         "lambda = { dist = \"uniform\", min = 0.1, max = 0.9 }\n" + extra;
}

// The "stopping: ..." line of a run's stderr.
std::string StopLine(const std::string& err) {
  std::smatch m;
  const std::regex line("stopping: [^\n]*");
  return std::regex_search(err, m, line) ? m.str() : std::string();
}

TEST(CampaignRunUntil, StopsAtTheSameFlightForAnyThreadCount) {
  const std::string dir = test::FreshDirectory("until");
  const std::string spec = dir + "/s.toml";
  WriteFile(spec, SmallSpec(400, "[stopping]\nbatch_flights = 20\nrule = \"halfwidth(P(survive)) <= 0.01\"\n"));
  const std::string rule = "--until 'halfwidth(P(survive), arm=no_ftc) <= 0.05'";
  const test::CommandResult one =
      test::Run(kShc + " campaign run " + spec + " --db " + dir + "/t1.sqlite --threads 1 " + rule);
  const test::CommandResult two =
      test::Run(kShc + " campaign run " + spec + " --db " + dir + "/t2.sqlite --threads 2 " + rule);
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(two.exit_code, 0) << two.err;
  const std::string stop = StopLine(one.err);
  ASSERT_NE(stop.find("rule met"), std::string::npos) << one.err;
  EXPECT_EQ(stop, StopLine(two.err));
  // It stopped early, at a batch boundary, with every flight before the stop flown in both arms.
  const std::int64_t rows = test::QueryInt(dir + "/t1.sqlite", "SELECT COUNT(*) FROM flight");
  const std::int64_t last = test::QueryInt(dir + "/t1.sqlite", "SELECT MAX(flight_index) FROM flight");
  EXPECT_LT(last + 1, 400);
  EXPECT_EQ((last + 1) % 20, 0);
  EXPECT_EQ(rows, 2 * (last + 1));
  EXPECT_NE(stop.find("after flight " + std::to_string(last)), std::string::npos) << stop;
  EXPECT_EQ(test::CliContentHash(kShc, dir + "/t1.sqlite"), test::CliContentHash(kShc, dir + "/t2.sqlite"));
}

TEST(CampaignRunUntil, BadRuleIsExit2NamingTheKeyAndWritesNothing) {
  const std::string dir = test::FreshDirectory("until_bad");
  const std::string spec = dir + "/s.toml";
  WriteFile(spec, SmallSpec(10));
  const test::CommandResult r =
      test::Run(kShc + " campaign run " + spec + " --db " + dir + "/x.sqlite --until 'halfwidth(P(win)) <= 0.1'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--until"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/x.sqlite"));
  const test::CommandResult arm = test::Run(kShc + " campaign run " + spec + " --db " + dir +
                                            "/x.sqlite --until 'width(P(fail), arm=oracle_fdd) < 0.1'");
  EXPECT_EQ(arm.exit_code, 2);
  EXPECT_NE(arm.err.find("not one of the campaign's arms"), std::string::npos) << arm.err;

  const std::string table = dir + "/t.toml";
  WriteFile(table, SmallSpec(10, "[stopping]\nrule = \"halfwidth(P(survive) <= 0.01\"\nbatch_flights = 0\n"));
  const test::CommandResult bad = test::Run(kShc + " campaign check " + table);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("stopping.rule"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("stopping.batch_flights"), std::string::npos) << bad.err;
}

// A worst-case search over (λ, onset) of the left servo in no_ftc.
std::string SearchSpec(int flights, int evaluations) {
  return SmallSpec(flights, "[search]\nmode = \"worst_case\"\nobjective = \"max_tracking_error_m\"\narm = \"no_ftc\"\n"
                            "evaluations = " + std::to_string(evaluations) + "\n");
}

TEST(CampaignSearch, SameSearchForAnyThreadCountAndItsWorstCaseReplays) {
  const std::string dir = test::FreshDirectory("search");
  const std::string spec = dir + "/s.toml";
  WriteFile(spec, SearchSpec(10, 30));
  const test::CommandResult one = test::Run(kShc + " campaign search " + spec + " --threads 1 -o " + dir + "/one.json");
  const test::CommandResult two = test::Run(kShc + " campaign search " + spec + " --threads 2 -o " + dir + "/two.json");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(two.exit_code, 0) << two.err;
  nlohmann::json a = nlohmann::json::parse(test::ReadAll(dir + "/one.json"));
  nlohmann::json b = nlohmann::json::parse(test::ReadAll(dir + "/two.json"));
  ASSERT_EQ(a.at("flights").size(), b.at("flights").size());
  for (std::size_t i = 0; i < a.at("flights").size(); ++i) {  // every record but its wall-clock cost
    for (nlohmann::json* j : {&a.at("flights")[i].at("record"), &b.at("flights")[i].at("record")}) {
      j->erase("wall_ms");
      j->erase("synthesis_ms");
    }
    EXPECT_EQ(a.at("flights")[i], b.at("flights")[i]) << i;
  }
  EXPECT_EQ(a.at("worst_cases"), b.at("worst_cases"));
  for (const nlohmann::json& f : a.at("flights")) {
    EXPECT_EQ(f.at("design"), "search");
    EXPECT_EQ(f.at("stratum"), "left");
  }
  // The worst case's replay command flies the same record.
  const nlohmann::json& worst = a.at("worst_cases")[0];
  std::string replay = worst.at("replay")[0].get<std::string>();
  ASSERT_EQ(replay.rfind("shc ", 0), 0u);
  const test::CommandResult fly = test::Run(kShc + replay.substr(3) + " --json");
  ASSERT_EQ(fly.exit_code, 0) << fly.err;
  EXPECT_EQ(nlohmann::json::parse(fly.out).at("max_tracking_error_m").get<double>(), worst.at("value").get<double>());
}

// The check on real flights: the worst case found is at least as bad as the worst of 500
// plain Monte Carlo flights of the same spec. The scene is hover for 20 s with λ in [0.55, 1] (no_ftc
// survives it: the boundary at onset 10 s is λ* ≈ 0.48), so the tracking error is not cut off by
// the envelope (a flight that leaves the 15 m corridor stops there, and every such flight has a
// maximum tracking error of about 15.2 m).
TEST(CampaignSearch, WorstCaseAtLeastAsBadAsThe500FlightMonteCarlo) {
  const std::string dir = test::FreshDirectory("search_mc");
  const std::string spec = dir + "/s.toml";
  WriteFile(spec, "[campaign]\nname = \"wh\"\nseed = 77\nflights = 500\narms = [\"no_ftc\"]\nduration_s = 20.0\n"
                  "model = \"" + kModel + "\"\n[scene]\npath = [[0.0, 0.0, 0.0]]\n[fault]\nactuator = \"left\"\n"
                  "time_s = { dist = \"uniform\", min = 2.0, max = 15.0 }\n"
                  "lambda = { dist = \"uniform\", min = 0.55, max = 1.0 }\n"
                  "[search]\nmode = \"worst_case\"\nobjective = \"max_tracking_error_m\"\nevaluations = 150\n");
  const test::CommandResult mc = test::Run(kShc + " campaign run " + spec + " --db " + dir + "/mc.sqlite --threads 2");
  ASSERT_EQ(mc.exit_code, 0) << mc.err;
  const test::CommandResult search = test::Run(kShc + " campaign search " + spec + " --threads 2 -o " + dir + "/w.json");
  ASSERT_EQ(search.exit_code, 0) << search.err;
  const double found = nlohmann::json::parse(test::ReadAll(dir + "/w.json")).at("worst_cases")[0].at("value");
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2((dir + "/mc.sqlite").c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db, "SELECT MAX(max_tracking_error_m) FROM flight WHERE arm = 'no_ftc'", -1, &st, nullptr);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  const double worst_mc = sqlite3_column_double(st, 0);
  sqlite3_finalize(st);
  sqlite3_close(db);
  std::printf("worst max_tracking_error_m: search %.6f m (%s), 500 Monte Carlo flights %.6f m\n", found,
              search.out.c_str(), worst_mc);
  EXPECT_GE(found, worst_mc);
}

TEST(CampaignSearch, BadInputIsExit2NamingTheKey) {
  const std::string dir = test::FreshDirectory("search_bad");
  struct Case {
    std::string search;
    std::string key;
  };
  for (const Case& c : {Case{"mode = \"worst_case\"\nobjective = \"max_tracking_error_m\"\ncoordinates = [\"fault.bias\"]\n",
                             "search.coordinates"},
                        Case{"mode = \"worst_case\"\nobjective = \"not_a_field\"\n", "search.objective"},
                        Case{"mode = \"boundary\"\n", "search.onsets_s"}}) {
    WriteFile(dir + "/s.toml", SmallSpec(10, "[search]\n" + c.search));
    const test::CommandResult r = test::Run(kShc + " campaign search " + dir + "/s.toml -o " + dir + "/out.json");
    EXPECT_EQ(r.exit_code, 2) << c.key << ": " << r.err;
    EXPECT_NE(r.err.find(c.key), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir + "/out.json"));
  }
  WriteFile(dir + "/n.toml", SmallSpec(10));
  const test::CommandResult none = test::Run(kShc + " campaign search " + dir + "/n.toml");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("search"), std::string::npos);
}

}  // namespace
}  // namespace shc
