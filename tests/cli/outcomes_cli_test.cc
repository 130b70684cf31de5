// Outcomes along paths, end to end (issue 13): campaigns/path.toml flies under --limit with every
// arm, its faults begin all along the path (checked from the records' fault_path_fraction), its
// obstacles are dispersed and every row is judged by the safety monitor; every replay command the
// report lists for a discordant survival pair re-flies its row bit for bit.

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/cli_db.h"
#include "tests/support/run_command.h"

namespace shc {
namespace {

const std::string kShc = SHC_CLI;
constexpr int kLimit = 12;

std::int64_t Count(const std::string& db, const std::string& sql) { return test::QueryInt(db, sql); }

class PathCampaignTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(test::FreshDirectory("outcomes_path"));
    db_ = new std::string(*dir_ + "/path.sqlite");
    const test::CommandResult r = test::Run(kShc + " campaign run " + SHC_SOURCE_DIR + "/campaigns/path.toml --db " +
                                            *db_ + " --threads 2 --limit " + std::to_string(kLimit));
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete db_;
    delete dir_;
  }
  static std::string* dir_;
  static std::string* db_;
};
std::string* PathCampaignTest::dir_ = nullptr;
std::string* PathCampaignTest::db_ = nullptr;

TEST_F(PathCampaignTest, FliesEveryArmWithoutErrorsAndJudgesEveryRow) {
  const std::string& db = *db_;
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM flight"), 4 * kLimit);
  for (const char* arm : {"shc", "reconfig_only", "no_ftc", "oracle_fdd"}) {
    EXPECT_EQ(Count(db, std::string("SELECT COUNT(*) FROM flight WHERE arm = '") + arm + "'"), kLimit) << arm;
  }
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM flight WHERE outcome IN ('error', 'infeasible_synthesis')"), 0);
  // The monitor's verdict is consistent with its own fields on every row.
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM flight WHERE survived = 1 AND (safety_violation <> '' OR t_unsafe_s IS NOT NULL)"), 0);
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM flight WHERE survived = 0 AND (safety_violation = '' OR t_unsafe_s IS NULL)"), 0);
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM flight WHERE mission_complete = 1 AND survived = 0"), 0);
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM flight WHERE (fault_actuator = -1) <> (recovered IS NULL)"), 0);
  // The envelope's losses are never survived.
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM flight WHERE survived = 1 AND outcome NOT IN ('reached_goal', 'timeout')"), 0);
}

TEST_F(PathCampaignTest, FaultsBeginAllAlongThePath) {
  const std::string& db = *db_;
  const std::int64_t faulty = Count(db, "SELECT COUNT(*) FROM flight WHERE arm = 'no_ftc' AND fault_actuator <> -1");
  ASSERT_GE(faulty, kLimit / 2);
  // Every faulty flight still flying at onset says where on the path its fault began; fault-free
  // flights do not.
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM flight WHERE fault_actuator <> -1 AND t_fault_s < flight_time_s "
                      "AND fault_path_fraction IS NULL"),
            0);
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM flight WHERE fault_actuator = -1 AND fault_path_fraction IS NOT NULL"), 0);
  // Spread: faults in the first and in the last quarter of the path, and in at least three of its
  // four quarters (positions of the no_ftc arm: the aircraft before the fault flies alike in all).
  EXPECT_GT(Count(db, "SELECT COUNT(*) FROM flight WHERE arm = 'no_ftc' AND fault_path_fraction < 0.25"), 0);
  EXPECT_GT(Count(db, "SELECT COUNT(*) FROM flight WHERE arm = 'no_ftc' AND fault_path_fraction > 0.75"), 0);
  EXPECT_GE(Count(db, "SELECT COUNT(DISTINCT MIN(CAST(fault_path_fraction * 4 AS INTEGER), 3)) FROM flight "
                      "WHERE arm = 'no_ftc' AND fault_path_fraction IS NOT NULL"),
            3);
}

TEST_F(PathCampaignTest, ObstaclesAreDispersedAndRecorded) {
  // Each flight's parameters list its obstacle; the flights' obstacles differ.
  EXPECT_EQ(Count(*db_, "SELECT COUNT(*) FROM flight WHERE json_extract(parameters_json, '$.applied.obstacles[0].radius_m') IS NULL"),
            0);
  EXPECT_GE(Count(*db_, "SELECT COUNT(DISTINCT json_extract(parameters_json, '$.applied.obstacles[0].radius_m')) FROM flight"),
            kLimit - 1);
}

// Severe hover faults judged with a 1.5 m corridor: shc and no_ftc disagree on a few flights
// (9 of 300 when this test was written), and every replay command the report lists for them
// re-flies its row bit for bit (shc replay exits 0 on a match, 1 on a mismatch).
TEST(OutcomesCliTest, EveryListedReplayCommandReproducesItsRow) {
  const std::string dir = test::FreshDirectory("outcomes_replay");
  {
    std::ofstream spec(dir + "/spec.toml");
    spec << "[campaign]\nname = \"discordant\"\nseed = 1313\nflights = 300\ndesign = \"lhs\"\n"
            "arms = [\"shc\", \"no_ftc\"]\nduration_s = 20.0\nmodel = \""
         << SHC_SOURCE_DIR
         << "/campaigns/models/xcell60.toml\"\n[fault]\nfault_free_share = 0.0\n"
            "actuator = { dist = \"choice\", values = [\"left\", \"right\", \"back\", \"tail\"] }\n"
            "time_s = { dist = \"uniform\", min = 1.0, max = 4.0 }\n"
            "lambda = { dist = \"uniform\", min = 0.1, max = 0.8 }\n"
            "[safety]\ncorridor_half_width_m = 1.5\n";
  }
  const std::string db = dir + "/out.sqlite";
  const test::CommandResult run = test::Run(kShc + " campaign run " + dir + "/spec.toml --db " + db + " --threads 2");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::string report = dir + "/report.json";
  const test::CommandResult r = test::Run(kShc + " report " + db + " --format json -o " + report);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(report);
  const nlohmann::json j = nlohmann::json::parse(in);
  const nlohmann::json& pair = j.at("survival").at(0).at("paired").at(0);
  const std::int64_t discordant =
      Count(db, "SELECT COUNT(*) FROM flight a JOIN flight b ON a.flight_index = b.flight_index "
                "WHERE a.arm = 'shc' AND b.arm = 'no_ftc' AND a.survived <> b.survived");
  ASSERT_GT(discordant, 0) << "no discordant survival pair: the test would check nothing";
  EXPECT_EQ(pair.at("discordant_survival_total").get<std::int64_t>(), discordant);
  ASSERT_EQ(static_cast<std::int64_t>(pair.at("discordant_survival").size()), discordant);
  for (const nlohmann::json& f : pair.at("discordant_survival")) {
    for (const char* key : {"replay_first", "replay_second"}) {
      const std::string c = f.at(key).get<std::string>();
      ASSERT_EQ(c.rfind("shc replay ", 0), 0u) << c;
      const test::CommandResult replay = test::Run(kShc + c.substr(3));
      EXPECT_EQ(replay.exit_code, 0) << c << "\n" << replay.out << replay.err;
    }
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace shc
