// The world sections of a campaign spec ([environment], [plant], [sensors]): reading, the rules
// with file:line:column, the design coordinates after the existing ones, sampled == applied.

#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/campaign/spec.h"

namespace shc::campaign {
namespace {

const std::string kModel = std::string(SHC_SOURCE_DIR) + "/campaigns/models/xcell60.toml";

std::string Base(int flights = 20) {
  return "[campaign]\nname = \"w\"\nseed = 5\nflights = " + std::to_string(flights) +
         "\ndesign = \"lhs\"\nduration_s = 30.0\nmodel = \"" + kModel +
         "\"\n[fault]\nfault_free_share = 0.5\ntime_s = { dist = \"uniform\", min = 2.0, max = 20.0 }\n"
         "lambda = { dist = \"uniform\", min = 0.2, max = 1.0 }\n"
         "[initial]\nposition_offset_m = { dist = \"normal\", mean = 0.0, sd = 0.1 }\n";
}

const std::string kWorld =
    "[environment]\n"
    "wind_speed_m_s = { dist = \"uniform\", min = 0.0, max = 8.0 }\n"
    "wind_from_deg = { dist = \"uniform\", min = 0.0, max = 360.0 }\n"
    "turbulence = \"dryden\"\n"
    "w20_m_s = { dist = \"uniform\", min = 0.0, max = 15.4 }\n"
    "altitude_m = 10.0\n"
    "[plant]\n"
    "body.mass_kg = { dist = \"uniform\", min = 7.4, max = 9.0 }\n"
    "body.cg_offset_x_m = { dist = \"uniform\", min = -0.02, max = 0.02 }\n"
    "[plant.scale]\n"
    "body.inertia_xx_kg_m2 = { dist = \"uniform\", min = 0.9, max = 1.1 }\n"
    "[sensors]\n"
    "position_bias_m = [0.1, -0.2, 0.0]\n"
    "attitude_bias_rad = { dist = \"uniform\", min = -0.01, max = 0.01 }\n"
    "rate_noise_scale = 2.0\n";

Result<Campaign> Load(const std::string& text) { return LoadCampaignFromText(text, "w.toml", "."); }

TEST(WorldSpecTest, WorldCoordinatesComeAfterTheExistingOnes) {
  const Result<Campaign> still = Load(Base());
  const Result<Campaign> world = Load(Base() + kWorld);
  ASSERT_TRUE(still.ok()) << FormatDiagnostics(still.errors());
  ASSERT_TRUE(world.ok()) << FormatDiagnostics(world.errors());
  const DesignDims a = DimsOf(still.value().spec), b = DimsOf(world.value().spec);
  // wind speed, direction, W20 (altitude constant); mass, cg x, inertia; attitude bias × 3.
  EXPECT_EQ(b.continuous, a.continuous + 3 + 3 + 3);
  EXPECT_EQ(b.stratified, a.stratified);
  // The existing parameters sample exactly as without the world (LHS coordinates per dimension).
  const Design da = MakeDesign(still.value().spec), db = MakeDesign(world.value().spec);
  for (int i = 0; i < 20; ++i) {
    const SampledFlight fa = SampleFlight(still.value().spec, da, i), fb = SampleFlight(world.value().spec, db, i);
    EXPECT_EQ(fa.flight.fault.onset_s, fb.flight.fault.onset_s) << i;
    EXPECT_EQ(fa.flight.fault.effectiveness, fb.flight.fault.effectiveness) << i;
    EXPECT_EQ(fa.flight.initial_position_offset_m, fb.flight.initial_position_offset_m) << i;
    EXPECT_TRUE(fa.flight.world.IsStill());
    EXPECT_EQ(nlohmann::json::parse(fa.sampled_json).count("world"), 0u) << "still air: no world key";
    EXPECT_FALSE(fb.flight.world.IsStill());
  }
  // A spec without world sections keeps its spec hash: no world sections in the resolved JSON.
  EXPECT_EQ(ResolvedSpecJson(still.value().spec).find("environment"), std::string::npos);
}

TEST(WorldSpecTest, SampledWorldReachesTheFlightSpecAndItsRecord) {
  const Result<Campaign> c = Load(Base() + kWorld);
  ASSERT_TRUE(c.ok()) << FormatDiagnostics(c.errors());
  const CampaignSpec& spec = c.value().spec;
  const Design d = MakeDesign(spec);
  for (int i = 0; i < 20; ++i) {
    const SampledFlight s = SampleFlight(spec, d, i);
    const World& w = s.flight.world;
    EXPECT_EQ(AppliedParametersJson(s.flight), s.sampled_json) << i;
    EXPECT_GE(w.wind_speed_m_s, 0.0);
    EXPECT_LE(w.wind_speed_m_s, 8.0);
    EXPECT_TRUE(w.dryden);
    ASSERT_EQ(w.plant.size(), 3u);  // Visit order: mass, inertia_xx, cg_offset_x
    EXPECT_EQ(w.plant[0].first, "body.mass_kg");
    EXPECT_EQ(w.plant[1].first, "body.inertia_xx_kg_m2");
    EXPECT_EQ(w.plant[2].first, "body.cg_offset_x_m");
    EXPECT_GE(w.plant[1].second, 0.9 * 0.18 - 1e-15);  // factor × the model file's 0.18
    EXPECT_LE(w.plant[1].second, 1.1 * 0.18 + 1e-15);
    EXPECT_EQ(w.sensor_bias[0], Vector3d(0.1, -0.2, 0.0));
    EXPECT_NE(w.sensor_bias[2](0), w.sensor_bias[2](1)) << "attitude bias drawn per axis";
    EXPECT_EQ(w.noise_scale[3], 2.0);
    EXPECT_FALSE(w.noise_scale[0].has_value());
    const nlohmann::json j = nlohmann::json::parse(s.sampled_json)["world"];
    EXPECT_EQ(j["plant"]["body.mass_kg"].get<double>(), w.plant[0].second);
    EXPECT_EQ(j["turbulence"], "dryden");
    EXPECT_EQ(j["noise_scale"]["rate"].get<double>(), 2.0);
    EXPECT_EQ(j["noise_scale"]["position"].get<double>(), s.flight.sensor_noise_scale);
  }
}

// Every rule of the world sections, all reported at once with file:line:column, key and rule.
TEST(WorldSpecTest, BadWorldInputIsRejectedNamingKeyAndRule) {
  const std::string bad =
      "[environment]\n"                                                  // line 14
      "wind_from_deg = nan\n"                                            // 24
      "turbulence = \"dryden\"\n"                                        // 22
      "w20_m_s = -1.0\n"                                                 // 23
      "[plant]\n"                                                        // 15
      "body.no_such = 1.0\n"                                             // 16
      "body.mass_kg = { dist = \"uniform\", min = 0.0, max = 9.0 }\n"    // 17
      "[plant.scale]\n"                                                  // 18
      "body.inertia_yy_kg_m2 = { dist = \"uniform\", min = -0.1, max = 1.1 }\n"  // 19
      "[sensors]\n"                                                      // 20
      "velocity_bias_m_s = [0.1, 0.2]\n";                                // 21
  const Result<Campaign> r = Load(Base() + bad);
  ASSERT_FALSE(r.ok());
  const std::string text = FormatDiagnostics(r.errors());
  auto has = [&](const std::string& key, int line, const std::string& rule) {
    for (const Diagnostic& d : r.errors()) {
      if (d.key.rfind(key, 0) == 0 && d.line == line && d.column > 0 && d.file == "w.toml" && d.rule.find(rule) != std::string::npos) {
        return true;
      }
    }
    return false;
  };
  EXPECT_TRUE(has("environment.wind_from_deg", 15, "finite")) << text;
  EXPECT_TRUE(has("environment.w20_m_s", 17, "[0, 30]")) << text;
  EXPECT_TRUE(has("plant.body.no_such", 19, "unknown model parameter")) << text;
  EXPECT_TRUE(has("plant.body.mass_kg", 20, "must be > 0")) << text;
  EXPECT_TRUE(has("plant.scale.body.inertia_yy_kg_m2", 22, "must be > 0")) << text;
  EXPECT_TRUE(has("sensors.velocity_bias_m_s", 24, "array of 3 numbers")) << text;
  EXPECT_EQ(r.errors().size(), 6u) << text;
}

TEST(WorldSpecTest, ScaleSupportIsCheckedAgainstTheLoadedModelsValue) {
  // wake_contraction 0.9 in the model file, range [0.5, 1]: factor 1.2 gives 1.08.
  const Result<Campaign> r = Load(Base() + "[plant.scale]\nmain_rotor.wake_contraction = 1.2\n");
  ASSERT_FALSE(r.ok());
  ASSERT_EQ(r.errors().size(), 1u) << FormatDiagnostics(r.errors());
  EXPECT_EQ(r.errors()[0].key, "plant.scale.main_rotor.wake_contraction");
  EXPECT_EQ(r.errors()[0].line, 15);
  EXPECT_NE(r.errors()[0].rule.find("in [0.5, 1]"), std::string::npos) << r.errors()[0].rule;
}

TEST(WorldSpecTest, WindDirectionIsMeteorological) {
  World w;
  w.wind_speed_m_s = 5.0;
  w.wind_from_deg = 0.0;  // from the north: blows south
  EXPECT_NEAR(SteadyWindNed(w)(0), -5.0, 1e-12);
  EXPECT_NEAR(SteadyWindNed(w)(1), 0.0, 1e-12);
  EXPECT_NEAR(MeanWindAxes(w).col(0)(0), -1.0, 1e-12) << "u along the direction the wind blows towards";
  w.wind_from_deg = 90.0;  // from the east: blows west; v (right of u) points north
  EXPECT_NEAR(SteadyWindNed(w)(1), -5.0, 1e-12);
  EXPECT_NEAR(MeanWindAxes(w).col(1)(0), 1.0, 1e-12);
}

}  // namespace
}  // namespace shc::campaign
