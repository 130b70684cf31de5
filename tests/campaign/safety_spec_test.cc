// The [safety] and [obstacles] sections of a campaign spec: values reach the FlightSpec, bad
// values are Diagnostics with file, line, column, key and rule, and a spec without them keeps its
// spec hash and its sampling.

#include <string>

#include <gtest/gtest.h>

#include "engine/campaign/spec.h"
#include "engine/shc/safety_monitor.h"

namespace shc::campaign {
namespace {

const std::string kModel = std::string(SHC_SOURCE_DIR) + "/campaigns/models/xcell60.toml";

std::string Spec(const std::string& extra = "") {
  return "[campaign]\nname = \"t\"\nseed = 5\nflights = 20\ndesign = \"lhs\"\nduration_s = 40.0\nmodel = \"" +
         kModel +
         "\"\n[scene]\npath = [[0.0, 0.0, 0.0], [10.0, 0.0, 0.0]]\n"
         "obstacles = [{ center = [5.0, 3.0, 0.0], radius_m = 1.0 }, { center = [5.0, -3.0, 0.0], radius_m = 1.5 }]\n"
         "goal_tolerance_m = 0.7\n[envelope]\nmax_path_deviation_m = 9.0\n"
         "[fault]\ntime_s = { dist = \"uniform\", min = 2.0, max = 20.0 }\n" + extra;
}

Result<CampaignSpec> Parse(const std::string& text) { return ParseCampaignSpec(text, "s.toml", "."); }

TEST(SafetySpecTest, AbsentSectionsKeepTheSpecHashAndTheThresholdsFollowTheEnvelope) {
  const Result<CampaignSpec> plain = Parse(Spec());
  ASSERT_TRUE(plain.ok());
  const Result<CampaignSpec> neutral = Parse(Spec("[safety]\n[obstacles]\nradius_scale = 1.0\n"));
  ASSERT_TRUE(neutral.ok());
  EXPECT_EQ(SpecHash(plain.value()), SpecHash(neutral.value()));
  const FlightSpec f = FlightSpecFor(plain.value(), MakeDesign(plain.value()), 3);
  const SafetyThresholds t = SafetyThresholdsFor(f);
  EXPECT_EQ(t.goal_tolerance_m, 0.7);
  EXPECT_EQ(t.corridor_half_width_m, 9.0);
  EXPECT_EQ(t.deadline_s, 40.0);
  EXPECT_EQ(t.recovery_tolerance_m, 0.7);
}

TEST(SafetySpecTest, SetValuesReachTheFlightAndTheSpecHash) {
  const Result<CampaignSpec> s = Parse(Spec(
      "[safety]\ngoal_tolerance_m = 1.0\ndeadline_s = 35\ncorridor_half_width_m = 4.0\nmax_attitude_rad = 0.5\n"
      "min_rotor_speed_fraction = 0.8\nsaturation_window_s = 1.0\nrecovery_tolerance_m = 2.0\nhold_time_s = 0.0\n"));
  ASSERT_TRUE(s.ok()) << FormatDiagnostics(s.errors());
  EXPECT_NE(SpecHash(s.value()), SpecHash(Parse(Spec()).value()));
  const SafetyThresholds t = SafetyThresholdsFor(FlightSpecFor(s.value(), MakeDesign(s.value()), 0));
  EXPECT_EQ(t.goal_tolerance_m, 1.0);
  EXPECT_EQ(t.deadline_s, 35.0);
  EXPECT_EQ(t.corridor_half_width_m, 4.0);
  EXPECT_EQ(t.max_attitude_rad, 0.5);
  EXPECT_EQ(t.min_rotor_speed_fraction, 0.8);
  EXPECT_EQ(t.saturation_window_s, 1.0);
  EXPECT_EQ(t.recovery_tolerance_m, 2.0);
  EXPECT_EQ(t.hold_time_s, 0.0);
}

TEST(SafetySpecTest, BadSafetyValuesAreDiagnosticsNamingTheKey) {
  const Result<CampaignSpec> s =
      Parse(Spec("[safety]\ngoal_tolerance_m = 0.0\ndeadline_s = \"soon\"\nmin_rotor_speed_fraction = 1.5\nwidth = 3\n"));
  ASSERT_FALSE(s.ok());
  std::string all;
  for (const Diagnostic& d : s.errors()) all += d.ToString() + "\n";
  EXPECT_EQ(s.errors().size(), 4u) << all;
  for (const char* key : {"safety.goal_tolerance_m", "safety.deadline_s", "safety.min_rotor_speed_fraction",
                          "safety.width"}) {
    EXPECT_NE(all.find(key), std::string::npos) << key << " in\n" << all;
  }
  EXPECT_NE(all.find("s.toml:"), std::string::npos) << all;
  EXPECT_NE(all.find("unknown key"), std::string::npos) << all;
}

TEST(SafetySpecTest, ObstaclesMoveAndScaleAlikeAndTheRecordSaysWhere) {
  const Result<CampaignSpec> s = Parse(Spec(
      "[obstacles]\ncenter_offset_m = { dist = \"uniform\", min = -1.0, max = 1.0 }\n"
      "radius_scale = { dist = \"uniform\", min = 0.5, max = 2.0 }\n"));
  ASSERT_TRUE(s.ok()) << FormatDiagnostics(s.errors());
  const CampaignSpec& spec = s.value();
  const Design design = MakeDesign(spec);
  const SampledFlight f = SampleFlight(spec, design, 7);
  const auto& o = f.flight.scene.obstacles;
  ASSERT_EQ(o.size(), 2u);
  const Vector3d offset = o[0].center - Vector3d(5.0, 3.0, 0.0);
  EXPECT_LE(offset.cwiseAbs().maxCoeff(), 1.0);
  EXPECT_GT(offset.norm(), 0.0);
  EXPECT_NEAR((o[1].center - Vector3d(5.0, -3.0, 0.0) - offset).norm(), 0.0, 1e-12) << "one offset for all";
  EXPECT_NEAR(o[1].radius_m / 1.5, o[0].radius_m / 1.0, 1e-12) << "one scale for all";
  EXPECT_EQ(AppliedParametersJson(f.flight), f.sampled_json) << "applied == sampled, obstacles included";
  EXPECT_NE(f.sampled_json.find("\"obstacles\""), std::string::npos);
  // Flights differ: the obstacle is a design coordinate.
  EXPECT_NE(SampleFlight(spec, design, 8).flight.scene.obstacles[0].center, o[0].center);
}

TEST(SafetySpecTest, ObstacleDispersionsOutsideTheirBoundsAreDiagnostics) {
  const Result<CampaignSpec> s = Parse(Spec(
      "[obstacles]\ncenter_offset_m = { dist = \"uniform\", min = -20.0, max = 1.0 }\nradius_scale = 0.0\n"));
  ASSERT_FALSE(s.ok());
  std::string all;
  for (const Diagnostic& d : s.errors()) all += d.ToString() + "\n";
  EXPECT_NE(all.find("obstacles.center_offset_m"), std::string::npos) << all;
  EXPECT_NE(all.find("obstacles.radius_scale"), std::string::npos) << all;
}

}  // namespace
}  // namespace shc::campaign
