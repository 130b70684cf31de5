// The LNN training spec: the shipped file loads; unknown keys, bad values and missing keys are
// reported together with file, line and key.

#include "engine/fdd_io/lnn_training_spec.h"

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace shc::fdd_io {
namespace {

std::string WriteSpec(const std::string& name, const std::string& text) {
  const std::string dir = ::testing::TempDir() + "/shc_lnn_spec_test";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

const char* kValid = R"(model = "../models/xcell60.toml"
seed = 7
lambdas = [0.4, 0.6]
bias = 0.0
fault_time_s = 5.0
duration_s = 20.0
skip_after_onset_s = 0.5
include_healthy_samples = true
healthy_from_s = 1.0
robust_loss = true
huber_scale = 0.05
max_iterations = 100
)";

bool Names(const Result<LnnTrainingSpec>& r, const std::string& key, const std::string& rule_part) {
  for (const Diagnostic& d : r.errors()) {
    if (d.key == key && d.rule.find(rule_part) != std::string::npos) return true;
  }
  return false;
}

TEST(LnnTrainingSpecTest, ShippedSpecLoads) {
  const Result<LnnTrainingSpec> r = LoadLnnTrainingSpec(std::string(SHC_SOURCE_DIR) + "/campaigns/lnn/xcell60.toml");
  ASSERT_TRUE(r.ok()) << FormatDiagnostics(r.errors());
  EXPECT_EQ(r.value().options.effectiveness, std::vector<double>{0.5});
  EXPECT_EQ(r.value().options.seed, 20160101u);
  EXPECT_EQ(std::filesystem::path(r.value().model_path).filename(), "xcell60.toml");
  EXPECT_TRUE(std::filesystem::exists(r.value().model_path)) << r.value().model_path;
  EXPECT_EQ(r.value().calibration.flights, 50);
}

TEST(LnnTrainingSpecTest, ValidSpecAndItsHash) {
  const Result<LnnTrainingSpec> r = LoadLnnTrainingSpec(WriteSpec("valid.toml", kValid));
  ASSERT_TRUE(r.ok()) << FormatDiagnostics(r.errors());
  EXPECT_TRUE(r.value().options.robust_loss);
  EXPECT_EQ(r.value().options.effectiveness, (std::vector<double>{0.4, 0.6}));
  EXPECT_EQ(r.value().calibration.flights, 50);  // [calibration] absent: defaults
  fdd::LnnTrainingOptions other = r.value().options;
  EXPECT_EQ(TrainingSpecHash(other), TrainingSpecHash(r.value().options));
  other.seed = 8;
  EXPECT_NE(TrainingSpecHash(other), TrainingSpecHash(r.value().options));
}

TEST(LnnTrainingSpecTest, EveryErrorAtOnce) {
  std::string text = kValid;
  text.replace(text.find("lambdas = [0.4, 0.6]"), 20, "lambdas = [0.4, 1.6]");
  text.replace(text.find("huber_scale = 0.05"), 18, "huber_scale = -1.0");
  text.replace(text.find("seed = 7"), 8, "seed = -7");
  text += "flights_per_actuator = 3\n[calibration]\nflights = 0\ncolour = 1\n";
  const std::string path = WriteSpec("bad.toml", text);
  const Result<LnnTrainingSpec> r = LoadLnnTrainingSpec(path);
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(Names(r, "lambdas[1]", "[0, 1]")) << FormatDiagnostics(r.errors());
  EXPECT_TRUE(Names(r, "huber_scale", "> 0")) << FormatDiagnostics(r.errors());
  EXPECT_TRUE(Names(r, "seed", "integer in [0, 2^63)")) << FormatDiagnostics(r.errors());
  EXPECT_TRUE(Names(r, "flights_per_actuator", "unknown key")) << FormatDiagnostics(r.errors());
  EXPECT_TRUE(Names(r, "calibration.flights", "[1, 100000]")) << FormatDiagnostics(r.errors());
  EXPECT_TRUE(Names(r, "calibration.colour", "unknown key")) << FormatDiagnostics(r.errors());
  for (const Diagnostic& d : r.errors()) {
    EXPECT_EQ(d.file, path);
    EXPECT_GT(d.line, 0) << d.key;
  }
}

TEST(LnnTrainingSpecTest, MissingKeyAndInconsistentTimes) {
  std::string text = kValid;
  text.erase(text.find("bias = 0.0\n"), 11);
  EXPECT_TRUE(Names(LoadLnnTrainingSpec(WriteSpec("missing.toml", text)), "bias", "missing key"));
  text = kValid;
  text.replace(text.find("duration_s = 20.0"), 17, "duration_s = 5.2");
  EXPECT_TRUE(Names(LoadLnnTrainingSpec(WriteSpec("short.toml", text)), "duration_s", "fault_time_s"));
}

}  // namespace
}  // namespace shc::fdd_io
