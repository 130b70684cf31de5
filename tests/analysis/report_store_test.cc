// The report reads a database written by the engine's SqliteStore (WAL mode, the schema embedded
// in the binary) and its counts equal the records that were written.

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "analysis/report/report.h"
#include "engine/campaign/store.h"
#include "tests/campaign/store_test_support.h"
#include "tests/support/results_db.h"

namespace shc::report {
namespace {

TEST(ReportOnSqliteStore, CountsEqualTheWrittenRecords) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("shc_report_store_" + std::to_string(::getpid()) + ".sqlite")).string();
  std::filesystem::remove(path);
  campaign::CampaignInfo info = campaign::test::TestCampaign();
  info.planned_flights = 300;
  std::uint64_t faulty = 0, detected = 0, fault_free = 0, fault_free_alarms = 0, safe_shc = 0;
  {
    auto store = campaign::SqliteStore::Create(path, info);
    ASSERT_TRUE(store.ok()) << FormatDiagnostics(store.errors());
    for (const char* arm : {"shc", "no_ftc"}) {
      for (int i = 0; i < 300; ++i) {
        const FlightRecord f = test::SyntheticFlight(i, arm);
        ASSERT_TRUE(store.value()->Write(f).ok());
        if (std::string(arm) != "shc") continue;
        if (f.fault_actuator >= 0) {
          ++faulty;
          detected += f.detected ? 1 : 0;
        } else {
          ++fault_free;
          fault_free_alarms += f.false_alarm ? 1 : 0;
        }
        safe_shc += f.outcome == FlightOutcome::kReachedGoal ? 1 : 0;
      }
    }
    ASSERT_TRUE(store.value()->Commit().ok());
  }
  const Result<nlohmann::json> report = BuildReport(path);
  ASSERT_TRUE(report.ok()) << FormatDiagnostics(report.errors());
  const nlohmann::json& c = report.value()["campaigns"][0];
  EXPECT_EQ(c["name"], info.name);
  ASSERT_EQ(c["arms"].size(), 2u);
  const nlohmann::json& a = c["arms"][0];
  EXPECT_EQ(a["name"], "shc");
  EXPECT_EQ(a["p_detect"]["k"].get<std::uint64_t>(), detected);
  EXPECT_EQ(a["p_detect"]["n"].get<std::uint64_t>(), faulty);
  EXPECT_EQ(a["p_false_alarm"]["k"].get<std::uint64_t>(), fault_free_alarms);
  EXPECT_EQ(a["p_false_alarm"]["n"].get<std::uint64_t>(), fault_free);
  EXPECT_EQ(a["outcomes"]["reached_goal"]["k"].get<std::uint64_t>(), safe_shc);
  EXPECT_EQ(c["paired"][0]["pairs"].get<int>(), 300);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace shc::report
