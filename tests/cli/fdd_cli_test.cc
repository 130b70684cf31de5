// End-to-end: `shc lnn train` (same seed, same bytes; the committed weights are reproduced) and
// `shc fdd calibrate` on a training spec (hover) and on a campaign spec (the scene's own flights):
// γ and its bound; bad weights/specs (exit 2, the reason, nothing written).

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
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
// The §7.2 scene (lmi controller, ISBP references): three flights of its first 5 s.
const std::string kCampaign = std::string(SHC_SOURCE_DIR) + "/campaigns/paper-7-2.toml";
const std::string kSmallCampaignCalibration = " --flights 3 --duration 5";
constexpr double kCampaignThreshold = 403212.8594349488;  // [fdd] threshold of campaigns/paper-7-2.toml
constexpr double kGammaTolerance = 1e-12;  // γ is an order statistic times the margin: exact but for rounding

std::string Replaced(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? s : s.replace(at, from.size(), to);
}

TEST(FddCliTest, TrainTwiceSameBytesAndTheCommittedWeights) {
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
  EXPECT_EQ(first, test::ReadAll(dir + "/b.json"));  // same machine, same bytes
  // The committed file: the same provenance exactly, the same numbers up to the BLAS. The
  // training flights' hover LQR comes from SLICOT on OpenBLAS, whose kernels are picked per CPU
  // (DYNAMIC_ARCH, docs/lmi.md §"Determinism"); ATLAS → OpenBLAS moved the weights by 3.3e-13 at
  // most (absolute; W entries are 5e-7 … 0.57). A change of the model, the spec or the fit moves
  // them by far more than kCrossMachineWeights.
  constexpr double kCrossMachineWeights = 1e-10;
  const nlohmann::json fresh = nlohmann::json::parse(first);
  const nlohmann::json committed = nlohmann::json::parse(test::ReadAll(kCommittedWeights));
  for (const char* key : {"format", "format_version", "model_hash", "training_spec_hash", "seed", "engine_version",
                          "flights", "lost_flights"}) {
    EXPECT_EQ(fresh[key], committed[key]) << key;
  }
  for (const char* servo : {"left", "right", "back", "tail"}) {
    const nlohmann::json& f = fresh["actuators"][servo];
    const nlohmann::json& c = committed["actuators"][servo];
    EXPECT_EQ(f["train_samples"], c["train_samples"]) << servo;
    EXPECT_EQ(f["validation_samples"], c["validation_samples"]) << servo;
    ASSERT_EQ(f["W"].size(), c["W"].size()) << servo;
    for (std::size_t i = 0; i < f["W"].size(); ++i) {
      EXPECT_NEAR(f["W"][i].get<double>(), c["W"][i].get<double>(), kCrossMachineWeights) << servo << " W" << i;
    }
    for (const char* scalar : {"b", "train_rmse", "validation_rmse"}) {
      EXPECT_NEAR(f[scalar].get<double>(), c[scalar].get<double>(), kCrossMachineWeights) << servo << " " << scalar;
    }
  }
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

TEST(FddCliTest, CalibrateOnACampaignSpecFliesItsScene) {
  const test::CommandResult r = test::Run(kShc + " fdd calibrate " + kCampaign + kSmallCampaignCalibration);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("WSSR calibration on campaign paper-7-2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("controller lmi"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("gamma = "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("raw WSSR maxima"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Clopper-Pearson one-sided 95 % upper bound"), std::string::npos) << r.out;

  const test::CommandResult js = test::Run(kShc + " fdd calibrate " + kCampaign + kSmallCampaignCalibration + " --json");
  ASSERT_EQ(js.exit_code, 0) << js.err;
  const nlohmann::json j = nlohmann::json::parse(js.out);
  EXPECT_EQ(j["spec_kind"], "campaign");
  EXPECT_EQ(j["campaign"], "paper-7-2");
  EXPECT_EQ(j["controller_mode"], "lmi");
  EXPECT_EQ(j["seed"], 72);
  EXPECT_EQ(j["flights"], 3);
  EXPECT_EQ(j["duration_s"], 5.0);
  EXPECT_EQ(j["persistence"], 3);
  EXPECT_EQ(j["target_false_alarm"], 0.01);
  EXPECT_EQ(j["margin"], 1.25);
  int flown = 0;
  for (const auto& [outcome, n] : j["outcomes"].items()) flown += n.get<int>();
  EXPECT_EQ(flown, 3) << j.dump(2);
  const nlohmann::json& persistent = j["persistent_wssr_max"];
  EXPECT_GT(persistent["min"].get<double>(), 0.0);
  EXPECT_LE(persistent["min"].get<double>(), persistent["median"].get<double>());
  EXPECT_LE(persistent["median"].get<double>(), persistent["max"].get<double>());
  // The persistent maximum is a maximum of window minima: never above the raw maximum.
  EXPECT_LE(persistent["max"].get<double>(), j["wssr_max"]["max"].get<double>());
  // p = 0.01 with N = 3: the ⌈0.99 · 4⌉ = 4th order statistic is capped at the largest, so
  // γ = margin × the largest persistent maximum and no calibration flight is above it.
  const double gamma = j["gamma"].get<double>();
  EXPECT_NEAR(gamma, 1.25 * persistent["max"].get<double>(), kGammaTolerance * gamma);
  EXPECT_EQ(j["flights_above_gamma"], 0);
  EXPECT_EQ(j["false_alarm_estimate"], 0.0);
  constexpr double kBoundTolerance = 1e-12;  // closed form vs Boost's Beta quantile
  EXPECT_NEAR(j["false_alarm_upper_95"].get<double>(), 1.0 - std::pow(0.05, 1.0 / 3.0), kBoundTolerance);
  // The spec's own [fdd] threshold, and how many of the three flights exceed it: all of them if
  // the smallest persistent maximum does, none if the largest does not, otherwise one or two.
  const double spec_threshold = j["spec_threshold"].get<double>();
  EXPECT_EQ(spec_threshold, kCampaignThreshold);
  const int above_spec = j["flights_above_spec_threshold"].get<int>();
  if (persistent["min"].get<double>() > spec_threshold) {
    EXPECT_EQ(above_spec, 3);
  } else if (persistent["max"].get<double>() <= spec_threshold) {
    EXPECT_EQ(above_spec, 0);
  } else {
    EXPECT_TRUE(above_spec == 1 || above_spec == 2) << above_spec;
  }

  // p = 0.5, margin 1: the ⌈0.5 · 4⌉ = 2nd order statistic, the median of three; the largest is
  // above it. Same flights (same seeds), so the same maxima.
  const test::CommandResult q = test::Run(kShc + " fdd calibrate " + kCampaign + kSmallCampaignCalibration +
                                          " --false-alarm 0.5 --margin 1 --json");
  ASSERT_EQ(q.exit_code, 0) << q.err;
  const nlohmann::json jq = nlohmann::json::parse(q.out);
  EXPECT_EQ(jq["persistent_wssr_max"], persistent);
  const double median = persistent["median"].get<double>();
  EXPECT_NEAR(jq["gamma"].get<double>(), median, kGammaTolerance * median);
  EXPECT_EQ(jq["flights_above_gamma"], median < persistent["max"].get<double>() ? 1 : 0);
}

TEST(FddCliTest, BadCampaignSpecExitsTwoNamingTheFileAndTheField) {
  const std::string dir = test::FreshDirectory("fdd_bad_campaign");
  std::string text = test::ReadAll(kCampaign);
  text = Replaced(text, "model = \"models/xcell60.toml\"",
                  "model = \"" + std::string(SHC_SOURCE_DIR) + "/campaigns/models/xcell60.toml\"");
  text = Replaced(text, "lnn_weights = \"models/lnn-xcell60.json\"",
                  "lnn_weights = \"" + std::string(SHC_SOURCE_DIR) + "/campaigns/models/lnn-xcell60.json\"");
  std::ofstream(dir + "/good.toml") << text;
  std::ofstream(dir + "/bad.toml") << Replaced(text, "duration_s = 180.0", "duration_s = -5.0");
  const test::CommandResult r = test::Run(kShc + " fdd calibrate " + dir + "/bad.toml" + kSmallCampaignCalibration);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.toml:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("campaign.duration_s: must be in [0.02, 3600] (got -5)"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  // The training spec's options that a campaign spec does not take, and bad overrides.
  const test::CommandResult w =
      test::Run(kShc + " fdd calibrate " + dir + "/good.toml --weights " + kCommittedWeights);
  EXPECT_EQ(w.exit_code, 2);
  EXPECT_NE(w.err.find("--weights: applies to an LNN training spec only"), std::string::npos) << w.err;
  const test::CommandResult f = test::Run(kShc + " fdd calibrate " + dir + "/good.toml --flights 0 --margin 0.5");
  EXPECT_EQ(f.exit_code, 2);
  EXPECT_NE(f.err.find("--flights: must be in [1, 100000]"), std::string::npos) << f.err;
  EXPECT_NE(f.err.find("--margin: must be in [1, 1e6]"), std::string::npos) << f.err;
  // Nothing written: the directory holds the two specs only.
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator{}), 2);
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
