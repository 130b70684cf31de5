// Strict model files: the shipped file, and every class of malformed input.

#include "engine/model_io/model_file.h"

#include <filesystem>
#include <fstream>
#include <regex>

#include <gtest/gtest.h>

#include "engine/model/canonical.h"
#include "tests/support/compare.h"

namespace shc::model_io {
namespace {

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = (std::filesystem::temp_directory_path() / ("shc_model_file_test_" + name + ".toml")).string();
  std::ofstream(path) << text;
  return path;
}

std::string Shipped() {
  std::ifstream in(test::SourcePath("campaigns/models/xcell60.toml"));
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(ModelFileTest, ShippedFileIsTheDocumentedParameterSet) {
  const Result<ModelFile> r = LoadModelFile(test::SourcePath("campaigns/models/xcell60.toml"));
  ASSERT_TRUE(r.ok()) << FormatDiagnostics(r.errors());
  EXPECT_EQ(r.value().name, "xcell60");
  EXPECT_EQ(model::CanonicalText(r.value().params), model::CanonicalText(model::HeliParameters{}));
  EXPECT_EQ(model::ModelHash(r.value().params), model::ModelHash(model::HeliParameters{}));
}

TEST(ModelFileTest, WrittenFileReadsBack) {
  model::HeliParameters p;
  p.body.mass_kg = 9.1;
  p.resolutions.r2_fuselage_downwash = false;
  const Result<ModelFile> r = LoadModelFile(WriteTemp("roundtrip", ModelToToml("x", p)));
  ASSERT_TRUE(r.ok()) << FormatDiagnostics(r.errors());
  EXPECT_EQ(model::CanonicalText(r.value().params), model::CanonicalText(p));
  EXPECT_NE(model::ModelHash(r.value().params), model::ModelHash(model::HeliParameters{}));
}

struct Case {
  const char* name;
  std::string from;     // text to replace in the shipped file
  std::string to;
  std::string key;      // expected dotted key in the message
  std::string rule;     // expected fragment of the rule
};

class MalformedModelFileTest : public ::testing::TestWithParam<Case> {};

TEST_P(MalformedModelFileTest, IsRejectedNamingFileLineAndKey) {
  const Case& c = GetParam();
  std::string text = Shipped();
  const auto at = text.find(c.from);
  ASSERT_NE(at, std::string::npos) << c.from;
  text.replace(at, c.from.size(), c.to);
  const std::string path = WriteTemp(c.name, text);
  const Result<ModelFile> r = LoadModelFile(path);
  ASSERT_FALSE(r.ok());
  const std::string message = FormatDiagnostics(r.errors());
  EXPECT_NE(message.find(path + ":"), std::string::npos) << message;
  EXPECT_TRUE(std::regex_search(message, std::regex(":[0-9]+:[0-9]+: "))) << message;  // line:column
  EXPECT_NE(message.find(c.key), std::string::npos) << message;
  EXPECT_NE(message.find(c.rule), std::string::npos) << message;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, MalformedModelFileTest,
    ::testing::Values(
        Case{"unknown_key", "mass_kg = 8.2", "mass_kg = 8.2\nmas_kg = 8.2", "body.mas_kg", "unknown key"},
        Case{"missing_key", "mass_kg = 8.2\n", "", "body.mass_kg", "missing key"},
        Case{"out_of_range", "mass_kg = 8.2", "mass_kg = -8.2", "body.mass_kg", "must be > 0"},
        Case{"wrong_type", "radius_m = 0.775", "radius_m = \"big\"", "main_rotor.radius_m", "must be a number"},
        Case{"bad_flag", "servo_dynamics = false", "servo_dynamics = 0", "actuators.servo_dynamics", "true or false"},
        Case{"table_length", "airspeed_grid_m_s = [0.0, ", "airspeed_grid_m_s = [", "tail_rotor.airspeed_grid_m_s",
             "exactly 11"},
        Case{"integer", "plant_substeps = 4", "plant_substeps = 0", "integration.plant_substeps", "must be in [1, 100]"},
        Case{"syntax", "mass_kg = 8.2", "mass_kg = = 8.2", "", "TOML syntax error"},
        Case{"unknown_section", "[body]", "[bodies]\nx = 1\n[body]", "bodies", "unknown key"},
        Case{"wake_range", "wake_contraction = 0.9", "wake_contraction = 1.5", "main_rotor.wake_contraction",
             "must be in [0.5, 1]"}),
    [](const ::testing::TestParamInfo<Case>& param_info) { return std::string(param_info.param.name); });

TEST(ModelFileTest, AllErrorsAreReportedTogether) {
  std::string text = Shipped();
  text.replace(text.find("mass_kg = 8.2"), 13, "mass_kg = -1");
  text.replace(text.find("radius_m = 0.775"), 16, "radius_m = 0");
  const Result<ModelFile> r = LoadModelFile(WriteTemp("two_errors", text));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.errors().size(), 2u) << FormatDiagnostics(r.errors());
}

TEST(ModelFileTest, MissingFileIsAnError) {
  const Result<ModelFile> r = LoadModelFile("/nonexistent/dir/model.toml");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.errors()[0].ToString().find("/nonexistent/dir/model.toml"), std::string::npos);
}

}  // namespace
}  // namespace shc::model_io
