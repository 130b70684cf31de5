// The world end to end (docs/world.md): a --limit slice of campaigns/robustness.toml flies, its
// records carry the sampled and applied world, a disturbed flight replays bit for bit, and the
// report shows the wind and turbulence strata; bad world input exits 2 with file:line:column,
// key and rule, and writes no database.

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
const std::string kSource = SHC_SOURCE_DIR;
const std::string kModel = kSource + "/campaigns/models/xcell60.toml";

TEST(WorldCliTest, RobustnessSliceFliesReplaysAndReportsItsStrata) {
  const std::string dir = test::FreshDirectory("world_robustness");
  const std::string db = dir + "/rob.sqlite";
  const test::CommandResult run =
      test::Run(kShc + " campaign run " + kSource + "/campaigns/robustness.toml --db " + db + " --limit 4 --threads 2");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(test::QueryInt(db, "SELECT COUNT(*) FROM flight"), 12);  // 4 flights × shc, no_ftc, oracle_fdd
  // Every flight carries its world, sampled and applied alike (mass: factor × the model's 8.2 kg).
  EXPECT_EQ(test::QueryInt(db, "SELECT COUNT(*) FROM flight WHERE json_extract(parameters_json, "
                               "'$.applied.world.turbulence') = 'dryden'"), 12);
  EXPECT_EQ(test::QueryInt(db, "SELECT COUNT(*) FROM flight WHERE json_extract(parameters_json, "
                               "'$.applied.world.plant.\"body.mass_kg\"') = json_extract(parameters_json, "
                               "'$.sampled.world.plant.\"body.mass_kg\"') AND json_extract(parameters_json, "
                               "'$.applied.world.plant.\"body.mass_kg\"') BETWEEN 0.9 * 8.2 AND 1.1 * 8.2"), 12);
  EXPECT_EQ(test::QueryInt(db, "SELECT COUNT(DISTINCT json_extract(parameters_json, '$.applied.world.wind_speed_m_s')) "
                               "FROM flight"), 4);
  // A disturbed flight (wind, turbulence, dispersed plant, biases) replays bit for bit.
  const test::CommandResult replay = test::Run(kShc + " replay " + db + " --flight 1 --arm no_ftc");
  EXPECT_EQ(replay.exit_code, 0) << replay.out << replay.err;
  EXPECT_NE(replay.out.find("matches its row bit for bit"), std::string::npos) << replay.out;

  const std::string json_path = dir + "/report.json", md_path = dir + "/report.md";
  ASSERT_EQ(test::Run(kShc + " report " + db + " -o " + json_path + " --format json").exit_code, 0);
  ASSERT_EQ(test::Run(kShc + " report " + db + " -o " + md_path + " --format md").exit_code, 0);
  const nlohmann::json report = nlohmann::json::parse(test::ReadAll(json_path));
  for (const nlohmann::json& arm : report["campaigns"][0]["arms"]) {
    for (const char* key : {"wind_speed_m_s", "w20_m_s"}) {
      const nlohmann::json& bins = arm["world_strata"][key];
      ASSERT_EQ(bins.size(), 5u) << key;
      std::uint64_t n = 0;
      for (const nlohmann::json& b : bins) n += b["n"].get<std::uint64_t>();
      EXPECT_EQ(n, 4u) << arm["name"] << " " << key;
    }
    // Wind 0–8 m/s: the flights spread over the wind bins, none above 8.
    EXPECT_EQ(arm["world_strata"]["wind_speed_m_s"][4]["n"], 0);
  }
  const std::string md = test::ReadAll(md_path);
  EXPECT_NE(md.find("World strata: wind and turbulence"), std::string::npos);
  EXPECT_NE(md.find("| W20 [m/s] | N | P(detect) | P(false alarm) | P(safe) |"), std::string::npos);
  std::filesystem::remove_all(dir);
}

struct BadWorld {
  const char* name;
  std::string text;  // appended to the base spec (which has 8 lines)
  int line;
  std::string key;
  std::string rule;
};

TEST(WorldCliTest, BadWorldInputExits2NamingFileLineColumnKeyAndRuleAndWritesNoDatabase) {
  const std::string dir = test::FreshDirectory("world_bad");
  const std::string base = "[campaign]\nname = \"bad\"\nseed = 1\nflights = 2\narms = [\"shc\"]\nduration_s = 2.0\n"
                           "model = \"" + kModel + "\"\n[fault]\n";
  const BadWorld cases[] = {
      {"negative_w20", "[environment]\nturbulence = \"dryden\"\nw20_m_s = -1.0\n", 11, "environment.w20_m_s",
       "must lie in [0, 30]"},
      {"direction_nan", "[environment]\nwind_from_deg = nan\n", 10, "environment.wind_from_deg", "must be finite"},
      {"direction_inf", "[environment]\nwind_from_deg = inf\n", 10, "environment.wind_from_deg", "must be finite"},
      {"no_such", "[plant]\nbody.no_such = 1.0\n", 10, "plant.body.no_such", "unknown model parameter"},
      {"mass_to_zero", "[plant]\nbody.mass_kg = { dist = \"uniform\", min = 0.0, max = 9.0 }\n", 10,
       "plant.body.mass_kg", "leaves the parameter's range: must be > 0"},
      {"mass_scale_to_zero", "[plant.scale]\nbody.mass_kg = { dist = \"uniform\", min = 0.0, max = 1.1 }\n", 10,
       "plant.scale.body.mass_kg", "must be > 0"},
      {"bias_shape", "[sensors]\nposition_bias_m = [0.1, 0.2]\n", 10, "sensors.position_bias_m",
       "must be an array of 3 numbers"},
      {"bias_type", "[sensors]\nrate_bias_rad_s = [0.1, \"x\", 0.0]\n", 10, "sensors.rate_bias_rad_s",
       "must be an array of 3 numbers"},
  };
  for (const BadWorld& c : cases) {
    const std::string spec = dir + "/" + c.name + ".toml";
    std::ofstream(spec) << base + c.text;
    const std::string db = dir + "/" + c.name + ".sqlite";
    for (const std::string& command : {kShc + " campaign check " + spec, kShc + " campaign run " + spec + " --db " + db}) {
      const test::CommandResult r = test::Run(command);
      EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.err;
      EXPECT_NE(r.err.find(spec + ":" + std::to_string(c.line) + ":"), std::string::npos) << c.name << ": " << r.err;
      EXPECT_NE(r.err.find(c.key), std::string::npos) << c.name << ": " << r.err;
      EXPECT_NE(r.err.find(c.rule), std::string::npos) << c.name << ": " << r.err;
    }
    EXPECT_FALSE(std::filesystem::exists(db)) << c.name << ": no database for a bad spec";
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace shc
