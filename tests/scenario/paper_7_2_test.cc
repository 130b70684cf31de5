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
}

TEST(Paper72Test, ShcReachesTheGoalAndRePlansBecauseTheReferenceIsUnreachable) {
  const nlohmann::json j = Fly("--arm shc", "paper-7-2-shc.svg");
  EXPECT_EQ(j["outcome"], "reached_goal") << j.dump(2);
  EXPECT_GT(j["min_clearance_m"].get<double>(), 0.0);
  EXPECT_EQ(j["isolated_actuator"], 0);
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
