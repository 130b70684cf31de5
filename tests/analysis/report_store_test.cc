// The report reads a database written by the engine's SqliteStore (WAL mode, the schema embedded
// in the binary) and its counts equal the records that were written.

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "analysis/report/report.h"
#include "engine/campaign/store.h"
#include "tests/support/results_db.h"

namespace shc::report {
namespace {

FlightRecord ToRecord(const test::TestFlight& f) {
  FlightRecord r;
  r.flight_index = f.flight_index;
  r.arm = f.arm;
  r.seed = static_cast<std::uint64_t>(f.flight_index) * 7919u + 1u;
  r.fault_actuator = f.fault_actuator;
  r.fault_kind = f.fault_kind;
  r.t_fault = f.t_fault_s;
  r.fault_lambda = f.fault_lambda;
  r.fault_bias = f.fault_bias;
  FlightOutcomeFromName(f.outcome, &r.outcome);
  r.flight_time_s = f.flight_time_s;
  r.detected = f.detected;
  r.detection_delay_s = f.detection_delay_s;
  if (f.detected && f.t_fault_s && f.detection_delay_s) r.t_detect = *f.t_fault_s + *f.detection_delay_s;
  r.t_alarm = r.t_detect;
  r.false_alarm = f.false_alarm;
  r.false_alarm_count = f.false_alarm_count;
  r.wssr_max_pre_onset = f.wssr_max_pre_onset;
  r.wssr_max_post_onset = f.wssr_max_post_onset;
  r.isolated_actuator = f.isolated_actuator;
  r.lambda_hat = f.lambda_hat;
  r.bias_hat = f.bias_hat;
  return r;
}

TEST(ReportOnSqliteStore, CountsEqualTheWrittenRecords) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("shc_report_store_" + std::to_string(::getpid()) + ".sqlite")).string();
  std::filesystem::remove(path);
  campaign::CampaignInfo info;
  info.name = "store";
  info.spec_hash = "h";
  info.engine_version = "0.1.0";
  info.git_sha = "g";
  info.model_hash = "m";
  info.lnn_hash = "l";
  info.planned_flights = 300;
  info.arms = {"shc", "no_ftc"};
  std::uint64_t faulty = 0, detected = 0, fault_free = 0, fault_free_alarms = 0, safe_shc = 0;
  {
    auto store = campaign::SqliteStore::Create(path, info);
    ASSERT_TRUE(store.ok()) << FormatDiagnostics(store.errors());
    for (const char* arm : {"shc", "no_ftc"}) {
      for (int i = 0; i < 300; ++i) {
        const test::TestFlight f = test::SyntheticFlight(i, arm);
        ASSERT_TRUE(store.value()->Write(ToRecord(f)).ok());
        if (std::string(arm) != "shc") continue;
        if (f.fault_actuator >= 0) {
          ++faulty;
          detected += f.detected ? 1 : 0;
        } else {
          ++fault_free;
          fault_free_alarms += f.false_alarm ? 1 : 0;
        }
        safe_shc += f.outcome == "reached_goal" ? 1 : 0;
      }
    }
    ASSERT_TRUE(store.value()->Commit().ok());
  }
  const Result<nlohmann::json> report = BuildReport(path);
  ASSERT_TRUE(report.ok()) << FormatDiagnostics(report.errors());
  const nlohmann::json& c = report.value()["campaigns"][0];
  EXPECT_EQ(c["name"], "store");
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
