// Arms as compositions, end to end: the demo campaign's content hash is the one measured before
// the flight loop was split into components (a --limit slice), a user arm that composes the
// oracle_fdd components flies the same flights as oracle_fdd, a delayed-oracle arm runs, and
// unknown components or parameters are exit 2 naming the key, with nothing written.

#include <sqlite3.h>

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "tests/support/cli_db.h"
#include "tests/support/run_command.h"

namespace shc {
namespace {

const std::string kShc = SHC_CLI;
const std::string kModel = std::string(SHC_SOURCE_DIR) + "/campaigns/models/xcell60.toml";

// `shc campaign run campaigns/demo.toml --limit 40`, 2 threads: `shc campaign hash` of that
// database (tests/cli/CMakeLists.txt says where it was measured and why it last moved).
constexpr const char* kDemoLimit40HashAtFe272db = DEMO_LIMIT_40_HASH;

TEST(ArmsCliTest, DemoSliceHashIsTheOneMeasuredBeforeTheComponents) {
  const std::string dir = test::FreshDirectory("arms_demo_slice");
  const std::string db = dir + "/demo.sqlite";
  const test::CommandResult r = test::Run(kShc + " campaign run " + SHC_SOURCE_DIR + "/campaigns/demo.toml --db " +
                                          db + " --threads 2 --limit 40");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(test::CliContentHash(kShc, db), std::string(kDemoLimit40HashAtFe272db) + "\n");
  std::filesystem::remove_all(dir);
}

// A small lqr campaign (4 s flights) with the given [campaign] arms line and extra tables.
std::string Spec(const std::string& arms, const std::string& tables) {
  return "[campaign]\nname = \"arms\"\nseed = 99\nflights = 12\ndesign = \"lhs\"\narms = " + arms +
         "\nduration_s = 4.0\nmodel = \"" + kModel +
         "\"\n[fault]\nfault_free_share = 0.2\n"
         "actuator = { dist = \"choice\", values = [\"left\", \"right\", \"back\", \"tail\"] }\n"
         "time_s = { dist = \"uniform\", min = 0.5, max = 2.0 }\n"
         "lambda = { dist = \"uniform\", min = 0.2, max = 1.0 }\n" + tables;
}

std::int64_t Count(const std::string& db, const std::string& sql) { return test::QueryInt(db, sql); }

TEST(ArmsCliTest, AUserArmOfTheOracleComponentsFliesExactlyAsOracleFdd) {
  const std::string dir = test::FreshDirectory("arms_user");
  test::WriteFile(dir + "/spec.toml",
            Spec("[\"oracle_fdd\", \"mine\", \"late\"]",
                 "[arms.mine]\ndiagnosis = { name = \"oracle\", delay_s = 0 }\nreconfiguration = \"lmi_library\"\n"
                 "planning = \"isbp_replan\"\n"
                 "[arms.late]\ndiagnosis = { name = \"oracle\", delay_s = 0.5 }\nreconfiguration = \"lmi_library\"\n"
                 "planning = \"isbp_replan\"\n"));
  const std::string db = dir + "/out.sqlite";
  const test::CommandResult r = test::Run(kShc + " campaign run " + dir + "/spec.toml --db " + db + " --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM flight"), 36);
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM flight WHERE arm = 'late'"), 12);
  // Same flights (common random numbers), same components: every value but the arm's name.
  const char* same =
      "SELECT COUNT(*) FROM flight a JOIN flight b ON a.flight_index = b.flight_index "
      "WHERE a.arm = 'oracle_fdd' AND b.arm = 'mine' AND a.outcome IS b.outcome AND "
      "a.final_position_error_m IS b.final_position_error_m AND a.max_tracking_error_m IS b.max_tracking_error_m "
      "AND a.time_saturated_s IS b.time_saturated_s AND a.t_detect_s IS b.t_detect_s";
  EXPECT_EQ(Count(db, same), 12);
  std::filesystem::remove_all(dir);
}

TEST(ArmsCliTest, UnknownComponentsAndParametersAreExitTwoNamingTheKey) {
  const std::string dir = test::FreshDirectory("arms_bad");
  struct Case {
    std::string arms, tables, key;
  };
  const Case cases[] = {
      {"[\"late\"]", "[arms.late]\ndiagnosis = { name = \"oracle\", delay = 0.5 }\nreconfiguration = \"none\"\nplanning = \"fixed\"\n",
       "arms.late.diagnosis.delay"},
      {"[\"late\"]", "[arms.late]\ndiagnosis = \"ekf\"\nreconfiguration = \"none\"\nplanning = \"fixed\"\n",
       "arms.late.diagnosis"},
      {"[\"late\"]", "[arms.late]\ndiagnosis = \"none\"\nreconfiguration = \"none\"\nplanning = \"fixed\"\nplan = 1\n",
       "arms.late.plan"},
      {"[\"late\"]", "[arms.late]\ndiagnosis = \"none\"\nreconfiguration = \"none\"\n", "arms.late.planning"},
      {"[\"shc\", \"nope\"]", "", "campaign.arms[1]"},
      {"[\"shc\"]", "[arms.shc]\ndiagnosis = \"none\"\nreconfiguration = \"none\"\nplanning = \"fixed\"\n", "arms.shc"},
      {"[\"shc\"]", "[arms.extra]\ndiagnosis = \"none\"\nreconfiguration = \"none\"\nplanning = \"fixed\"\n",
       "arms.extra"},
  };
  for (const Case& c : cases) {
    test::WriteFile(dir + "/spec.toml", Spec(c.arms, c.tables));
    const std::string db = dir + "/out.sqlite";
    const test::CommandResult r = test::Run(kShc + " campaign run " + dir + "/spec.toml --db " + db);
    EXPECT_EQ(r.exit_code, 2) << c.key << "\n" << r.err;
    EXPECT_NE(r.err.find(c.key + ":"), std::string::npos) << c.key << "\n" << r.err;
    EXPECT_FALSE(std::filesystem::exists(db)) << c.key;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace shc
