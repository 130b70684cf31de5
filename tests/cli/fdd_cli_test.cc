// End-to-end: `shc lnn train` (same seed, same bytes; the committed weights are reproduced) and
// `shc fdd calibrate` (γ and its bound), and bad weights/specs (exit 2, the reason, nothing written).

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/run_command.h"

namespace shc {
namespace {

const std::string kShc = SHC_CLI;
const std::string kSpec = std::string(SHC_SOURCE_DIR) + "/campaigns/lnn/xcell60.toml";
const std::string kCommittedWeights = std::string(SHC_SOURCE_DIR) + "/campaigns/models/lnn-xcell60.json";
// Small calibration runs: enough flights for a distribution, short enough for the cli label.
const std::string kSmallCalibration = " --flights 5 --duration 10";

std::string Replaced(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? s : s.replace(at, from.size(), to);
}

TEST(FddCliTest, TrainTwiceSameBytesEqualToTheCommittedWeights) {
  const std::string dir = test::FreshDirectory("lnn_train");
  const test::CommandResult a = test::Run(kShc + " lnn train " + kSpec + " -o " + dir + "/a.json");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  for (const char* servo : {"left", "right", "back", "tail"}) EXPECT_NE(a.out.find(servo), std::string::npos) << a.out;
  EXPECT_NE(a.out.find("validation RMSE"), std::string::npos) << a.out;
  const test::CommandResult b = test::Run(kShc + " lnn train " + kSpec + " -o " + dir + "/b.json --json");
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const nlohmann::json j = nlohmann::json::parse(b.out);
  EXPECT_GT(j["actuators"]["left"]["train_samples"].get<int>(), 0);
  const std::string first = test::ReadAll(dir + "/a.json");
  EXPECT_FALSE(first.empty());
  EXPECT_EQ(first, test::ReadAll(dir + "/b.json"));
  EXPECT_EQ(first, test::ReadAll(kCommittedWeights))
      << "retraining with campaigns/lnn/xcell60.toml no longer reproduces campaigns/models/lnn-xcell60.json";
}

TEST(FddCliTest, CalibratePrintsGammaAndTheBound) {
  const test::CommandResult r = test::Run(kShc + " fdd calibrate " + kSpec + kSmallCalibration);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("gamma = "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Clopper-Pearson one-sided 95 % upper bound"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("persistent maxima"), std::string::npos) << r.out;
  const test::CommandResult js =
      test::Run(kShc + " fdd calibrate " + kSpec + kSmallCalibration + " --weights " + kCommittedWeights + " --json");
  ASSERT_EQ(js.exit_code, 0) << js.err;
  const nlohmann::json j = nlohmann::json::parse(js.out);
  EXPECT_EQ(j["flights"], 5);
  const double gamma = j["gamma"].get<double>();
  EXPECT_GE(gamma, j["persistent_wssr_max"]["median"].get<double>());
  EXPECT_LE(j["persistent_wssr_max"]["min"].get<double>(), j["persistent_wssr_max"]["max"].get<double>());
  // 0 of 5 above γ: the one-sided Clopper–Pearson bound is 1 − 0.05^(1/5).
  constexpr double kBoundTolerance = 1e-12;  // closed form vs Boost's Beta quantile
  if (j["flights_above_gamma"] == 0) {
    EXPECT_NEAR(j["false_alarm_upper_95"].get<double>(), 1.0 - std::pow(0.05, 0.2), kBoundTolerance);
  }
}

TEST(FddCliTest, WeightsForAnotherModelAreRejected) {
  const std::string dir = test::FreshDirectory("lnn_bad_weights");
  const std::string text = test::ReadAll(kCommittedWeights);
  const auto at = text.find("\"model_hash\": \"");
  ASSERT_NE(at, std::string::npos);
  std::string other = text;
  other.replace(at + 15, 16, "0000000000000000");
  std::ofstream(dir + "/other.json") << other;
  const test::CommandResult r =
      test::Run(kShc + " fdd calibrate " + kSpec + kSmallCalibration + " --weights " + dir + "/other.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("other.json"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("model_hash"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("weights were trained for model 0000000000000000, this model is "), std::string::npos)
      << r.err;
}

TEST(FddCliTest, WeightsOfTheWrongShapeAreRejected) {
  const std::string dir = test::FreshDirectory("lnn_bad_shape");
  std::ofstream(dir + "/short.json") << Replaced(test::ReadAll(kCommittedWeights), "\"W\": [", "\"W\": [1.0, ");
  const test::CommandResult r =
      test::Run(kShc + " fdd calibrate " + kSpec + kSmallCalibration + " --weights " + dir + "/short.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("actuators.left.W: must be an array of exactly 6 numbers (got 7 entries)"), std::string::npos)
      << r.err;
  std::ofstream(dir + "/v2.json") << Replaced(test::ReadAll(kCommittedWeights), "\"format_version\": 1",
                                              "\"format_version\": 2");
  const test::CommandResult v =
      test::Run(kShc + " fdd calibrate " + kSpec + kSmallCalibration + " --weights " + dir + "/v2.json");
  EXPECT_EQ(v.exit_code, 2);
  EXPECT_NE(v.err.find("format_version: unsupported format version 2"), std::string::npos) << v.err;
}

TEST(FddCliTest, BadSpecExitsTwoAndWritesNothing) {
  const std::string dir = test::FreshDirectory("lnn_bad_spec");
  std::string text = test::ReadAll(kSpec);
  text = Replaced(text, "model = \"../models/xcell60.toml\"",
                  "model = \"" + std::string(SHC_SOURCE_DIR) + "/campaigns/models/xcell60.toml\"");
  text = Replaced(text, "lambdas = [0.5]", "lambdas = [1.5]");
  std::ofstream(dir + "/bad.toml") << text;
  const test::CommandResult r = test::Run(kShc + " lnn train " + dir + "/bad.toml -o " + dir + "/out.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("lambdas[0]: must be a number in [0, 1]"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/out.json"));
  const test::CommandResult c = test::Run(kShc + " fdd calibrate " + kSpec + " --flights 0");
  EXPECT_EQ(c.exit_code, 2);
  EXPECT_NE(c.err.find("--flights"), std::string::npos) << c.err;
}

}  // namespace
}  // namespace shc
