// The LNN weights file: canonical bytes, exact round trip, and strict reading (every broken rule
// is a diagnostic naming the key).

#include "engine/fdd_io/lnn_weights_file.h"

#include <string>

#include <gtest/gtest.h>

namespace shc::fdd_io {
namespace {

constexpr const char* kFile = "weights.json";

LnnWeightsFile Example() {
  LnnWeightsFile f;
  f.model_hash = "0123456789abcdef";
  f.training_spec_hash = "fedcba9876543210";
  f.seed = 20160101;
  f.engine_version = "0.1.0";
  f.flights = 8;
  f.lost_flights = 0;
  for (int i = 0; i < fdd::kFailable; ++i) {
    // Values with no short decimal form, so a lossy printer would show.
    for (int k = 0; k < fdd::kLnnInputs; ++k) f.weights.neuron[i].W(k) = 0.1 * (k + 1) / 3.0 - 0.01 * i;
    f.weights.neuron[i].b = -1.0 / 7.0 + i * 1e-17;
    f.report[i].train_rmse = 1.0 / 3.0 * 1e-3;
    f.report[i].validation_rmse = 2.0 / 3.0 * 1e-3;
    f.report[i].train_samples = 700 + i;
    f.report[i].validation_samples = 690 + i;
  }
  return f;
}

// Replaces the first occurrence of `from` in the canonical text (which must contain it).
std::string Edited(const std::string& from, const std::string& to) {
  std::string s = LnnWeightsToJson(Example());
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? s : s.replace(at, from.size(), to);
}

// True if some diagnostic names `key` and its rule contains `rule_part`.
::testing::AssertionResult HasDiagnostic(const Result<LnnWeightsFile>& r, const std::string& key,
                                         const std::string& rule_part) {
  if (r.ok()) return ::testing::AssertionFailure() << "parsed without error";
  for (const Diagnostic& d : r.errors()) {
    if (d.key == key && d.rule.find(rule_part) != std::string::npos && d.file == kFile) {
      return ::testing::AssertionSuccess();
    }
  }
  return ::testing::AssertionFailure() << "no diagnostic for " << key << " / " << rule_part << " in:\n"
                                       << FormatDiagnostics(r.errors());
}

TEST(LnnWeightsFileTest, RoundTripIsExact) {
  const LnnWeightsFile f = Example();
  const Result<LnnWeightsFile> r = ParseLnnWeights(LnnWeightsToJson(f), kFile);
  ASSERT_TRUE(r.ok()) << FormatDiagnostics(r.errors());
  const LnnWeightsFile& g = r.value();
  EXPECT_EQ(g.model_hash, f.model_hash);
  EXPECT_EQ(g.training_spec_hash, f.training_spec_hash);
  EXPECT_EQ(g.seed, f.seed);
  EXPECT_EQ(g.engine_version, f.engine_version);
  EXPECT_EQ(g.flights, f.flights);
  for (int i = 0; i < fdd::kFailable; ++i) {
    for (int k = 0; k < fdd::kLnnInputs; ++k) EXPECT_EQ(g.weights.neuron[i].W(k), f.weights.neuron[i].W(k));  // bitwise
    EXPECT_EQ(g.weights.neuron[i].b, f.weights.neuron[i].b);
    EXPECT_EQ(g.report[i].train_rmse, f.report[i].train_rmse);
    EXPECT_EQ(g.report[i].validation_rmse, f.report[i].validation_rmse);
    EXPECT_EQ(g.report[i].train_samples, f.report[i].train_samples);
    EXPECT_EQ(g.report[i].validation_samples, f.report[i].validation_samples);
  }
  EXPECT_EQ(LnnWeightsToJson(g), LnnWeightsToJson(f));
}

TEST(LnnWeightsFileTest, CanonicalBytes) {
  const std::string text = LnnWeightsToJson(Example());
  EXPECT_EQ(text, LnnWeightsToJson(Example()));
  EXPECT_EQ(text.rfind("{\n  \"format\": \"shc-lnn-weights\",\n  \"format_version\": 1,\n", 0), 0u) << text;
  EXPECT_LT(text.find("\"left\""), text.find("\"right\""));
  EXPECT_LT(text.find("\"right\""), text.find("\"back\""));
  EXPECT_LT(text.find("\"back\""), text.find("\"tail\""));
  EXPECT_NE(text.find("\"b\": -0.14285714285714285,"), std::string::npos) << text;  // %.17g
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(LnnWeightsHash(Example()).size(), 16u);
  LnnWeightsFile other = Example();
  other.weights.neuron[3].b = std::nextafter(other.weights.neuron[3].b, 1.0);  // one ulp
  EXPECT_NE(LnnWeightsToJson(other), text);
  EXPECT_NE(LnnWeightsHash(other), LnnWeightsHash(Example()));
}

TEST(LnnWeightsFileTest, WrongShapeOfW) {
  const std::string w = "\"W\": [";
  const Result<LnnWeightsFile> r = ParseLnnWeights(Edited(w, w + "1.5, "), kFile);  // 7 numbers in left
  EXPECT_TRUE(HasDiagnostic(r, "actuators.left.W", "exactly 6 numbers (got 7 entries)"));
  const Result<LnnWeightsFile> s = ParseLnnWeights(Edited(w, "\"W\": [\"x\", "), kFile);
  EXPECT_TRUE(HasDiagnostic(s, "actuators.left.W", "exactly 6"));
  const Result<LnnWeightsFile> t = ParseLnnWeights(Edited("\"b\": -0.14285714285714285", "\"b\": \"zero\""), kFile);
  EXPECT_TRUE(HasDiagnostic(t, "actuators.left.b", "must be a number"));
}

TEST(LnnWeightsFileTest, UnknownKey) {
  const Result<LnnWeightsFile> r = ParseLnnWeights(Edited("\"seed\":", "\"sead\": 3,\n  \"seed\":"), kFile);
  EXPECT_TRUE(HasDiagnostic(r, "sead", "unknown key"));
  const Result<LnnWeightsFile> s = ParseLnnWeights(Edited("\"W\":", "\"gain\": 1, \"W\":"), kFile);
  EXPECT_TRUE(HasDiagnostic(s, "actuators.left.gain", "unknown key"));
}

TEST(LnnWeightsFileTest, MissingActuator) {
  // Rename tail: tail is missing and "rudder" unknown.
  const Result<LnnWeightsFile> r = ParseLnnWeights(Edited("\"tail\":", "\"rudder\":"), kFile);
  EXPECT_TRUE(HasDiagnostic(r, "actuators.tail", "missing key"));
  EXPECT_TRUE(HasDiagnostic(r, "actuators.rudder", "unknown key"));
}

TEST(LnnWeightsFileTest, MissingTopLevelKey) {
  const Result<LnnWeightsFile> r = ParseLnnWeights(Edited("\"seed\": 20160101,\n", ""), kFile);
  EXPECT_TRUE(HasDiagnostic(r, "seed", "missing key"));
}

TEST(LnnWeightsFileTest, WrongVersion) {
  const Result<LnnWeightsFile> r = ParseLnnWeights(Edited("\"format_version\": 1", "\"format_version\": 2"), kFile);
  EXPECT_TRUE(HasDiagnostic(r, "format_version", "unsupported format version 2 (this shc reads version 1)"));
}

TEST(LnnWeightsFileTest, SyntaxErrorHasAPosition) {
  const Result<LnnWeightsFile> r = ParseLnnWeights("{\n  \"format\": ,\n}", kFile);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.errors()[0].line, 2);
  EXPECT_NE(r.errors()[0].rule.find("JSON syntax error"), std::string::npos);
}

TEST(LnnWeightsFileTest, HashMismatchNamesBothModels) {
  const std::string path = ::testing::TempDir() + "/shc_lnn_weights_test.json";
  {
    FILE* out = std::fopen(path.c_str(), "w");
    ASSERT_NE(out, nullptr);
    const std::string text = LnnWeightsToJson(Example());
    std::fwrite(text.data(), 1, text.size(), out);
    std::fclose(out);
  }
  const Result<LnnWeightsFile> ok = LoadLnnWeightsFile(path, "0123456789abcdef");
  EXPECT_TRUE(ok.ok()) << FormatDiagnostics(ok.errors());
  const Result<LnnWeightsFile> r = LoadLnnWeightsFile(path, "1111222233334444");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.errors()[0].file, path);
  EXPECT_EQ(r.errors()[0].key, "model_hash");
  EXPECT_EQ(r.errors()[0].rule,
            "weights were trained for model 0123456789abcdef, this model is 1111222233334444");
  const Result<LnnWeightsFile> missing = LoadLnnWeightsFile(path + ".absent");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.errors()[0].file, path + ".absent");
}

}  // namespace
}  // namespace shc::fdd_io
