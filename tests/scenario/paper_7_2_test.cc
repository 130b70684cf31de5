// Seed §7.2 on the nonlinear plant through the CLI: path (0,0,0) → (8,8,13) → (20,20,20), sphere
// at (10,10,10) with radius 1, left servo λ = 0.6 at 6.4 s. Writes the figures (SVG) into the
// build tree: tests/scenario/paper-7-2-{fault-free,shc,no_ftc}.svg.

#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/compare.h"
#include "tests/support/run_command.h"

namespace shc {
namespace {

constexpr double kFaultTime = 6.4;  // [fault] time_s of campaigns/paper-7-2.toml
// Measured 0.70 s with the calibrated threshold (docs/fdd.md §9); hover detection takes 0.14 s.
constexpr double kMaxDetectionDelay = 1.5;

nlohmann::json Fly(const std::string& args, const std::string& figure) {
  const std::string out = std::string(SHC_BINARY_DIR) + "/tests/scenario/" + figure;
  const test::CommandResult r = test::Run(std::string(SHC_CLI) + " fly " + test::SourcePath("campaigns/paper-7-2.toml") +
                                          " --json --plot " + out + " " + args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::file_size(out) > 10000) << out;
  return nlohmann::json::parse(r.out);
}

TEST(Paper72Test, FaultFreeFlightReachesTheGoalClearOfTheObstacle) {
  const nlohmann::json j = Fly("--fault none", "paper-7-2-fault-free.svg");
  EXPECT_EQ(j["outcome"], "reached_goal") << j.dump(2);
  EXPECT_GT(j["min_clearance_m"].get<double>(), 0.0);
  // [fdd] threshold is calibrated on this scene's fault-free flights (shc fdd calibrate).
  EXPECT_EQ(j["detected"], false) << j.dump(2);
  EXPECT_EQ(j["false_alarm"], false) << j.dump(2);
}

TEST(Paper72Test, ShcReachesTheGoalAndRePlansBecauseTheReferenceIsUnreachable) {
  const nlohmann::json j = Fly("--arm shc", "paper-7-2-shc.svg");
  EXPECT_EQ(j["outcome"], "reached_goal") << j.dump(2);
  EXPECT_GT(j["min_clearance_m"].get<double>(), 0.0);
  EXPECT_EQ(j["isolated_actuator"], 0);
  // With the threshold calibrated on the scene (not the hover value, which false-alarms at the
  // first reference steps), the first alarm, the detection and the isolation all follow the fault.
  EXPECT_EQ(j["false_alarm"], false) << j.dump(2);
  EXPECT_EQ(j["detected"], true) << j.dump(2);
  ASSERT_TRUE(j["t_alarm"].is_number()) << j.dump(2);
  EXPECT_GE(j["t_alarm"].get<double>(), kFaultTime);
  ASSERT_TRUE(j["t_isolate"].is_number()) << j.dump(2);
  EXPECT_GT(j["t_isolate"].get<double>(), j["t_detect"].get<double>());
  ASSERT_TRUE(j["detection_delay_s"].is_number()) << j.dump(2);
  EXPECT_LT(j["detection_delay_s"].get<double>(), kMaxDetectionDelay);
  // The evaluator (seed §6): with the post-fault design the reference being tracked is outside
  // the post-fault reachable set, so ISBP re-plans the rest of the path.
  EXPECT_EQ(j["reference_reachable"], false);
  EXPECT_EQ(j["replanned"], true);
}

TEST(Paper72Test, NoFtcKeepsTheFaultFreeControllerAndItsReferences) {
  // Recorded, not idealised: with the chapter's weights the reachable sets barely shrink at
  // λ = 0.6 (docs/planning.md), so the fault-free controller still reaches the goal here without
  // saturating — unlike the chapter's Fig. 12–13. The test pins what this model does.
  const nlohmann::json j = Fly("--arm no_ftc", "paper-7-2-no_ftc.svg");
  EXPECT_EQ(j["replanned"], false);
  EXPECT_TRUE(j["reference_reachable"].is_null());
  EXPECT_GT(j["min_clearance_m"].get<double>(), 0.0);
  RecordProperty("no_ftc_outcome", j["outcome"].get<std::string>());
  RecordProperty("no_ftc_time_saturated_s", std::to_string(j["time_saturated_s"].get<double>()));
}

}  // namespace
}  // namespace shc
