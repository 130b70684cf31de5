// Campaign specs: defaults, strict diagnostics, the spec hash, and FlightSpecFor (determinism,
// order independence, stratified counts, applied == sampled).

#include "engine/campaign/spec.h"

#include <algorithm>
#include <map>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace shc::campaign {
namespace {

const std::string kModel = std::string(SHC_SOURCE_DIR) + "/campaigns/models/xcell60.toml";

std::string Spec(const std::string& design, int flights, const std::string& extra = "") {
  return "[campaign]\nname = \"t\"\nseed = 99\nflights = " + std::to_string(flights) + "\ndesign = \"" + design +
         "\"\narms = [\"shc\", \"no_ftc\"]\nduration_s = 30.0\nmodel = \"" + kModel +
         "\"\n[fault]\nfault_free_share = 0.1\n"
         "actuator = { dist = \"choice\", values = [\"left\", \"right\", \"back\", \"tail\"] }\n"
         "kind = { dist = \"choice\", values = [\"abrupt\", \"incipient\"], weights = [3, 1] }\n"
         "time_s = { dist = \"uniform\", min = 2.0, max = 20.0 }\n"
         "lambda = { dist = \"truncated_normal\", mean = 0.6, sd = 0.3, min = 0.2, max = 1.0 }\n"
         "bias = { dist = \"uniform\", min = -0.2, max = 0.2 }\n"
         "[noise]\nscale = { dist = \"uniform\", min = 0.5, max = 2.0 }\n"
         "[initial]\nposition_offset_m = { dist = \"normal\", mean = 0.0, sd = 0.1 }\n" + extra;
}

CampaignSpec Parse(const std::string& text) {
  Result<CampaignSpec> r = ParseCampaignSpec(text, "t.toml", ".");
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : FormatDiagnostics(r.errors()));
  return r.ok() ? r.value() : CampaignSpec{};
}

TEST(CampaignSpecTest, DefaultsOfAMinimalSpec) {
  const CampaignSpec s = Parse("[campaign]\nname = \"m\"\nseed = 0\nflights = 3\nmodel = \"" + kModel + "\"\n");
  EXPECT_EQ(s.design, DesignKind::kMonteCarlo);
  ASSERT_EQ(s.arms.size(), 1u);
  EXPECT_EQ(s.arms[0].name, "shc");
  EXPECT_EQ(s.duration_s, 60.0);
  EXPECT_EQ(s.fault.fault_free_share, 1.0);  // no [fault]: fault-free campaign
  EXPECT_EQ(s.traces.policy, TracePolicy::kNone);
  EXPECT_EQ(s.fdd.persistence, 3);
  const Design d = MakeDesign(s);
  EXPECT_FALSE(FlightSpecFor(s, d, 2).fault.active());
}

TEST(CampaignSpecTest, DiagnosticsNameFileLineColumnKeyAndRule) {
  Result<CampaignSpec> r = ParseCampaignSpec(
      "[campaign]\nname = \"m\"\nseed = 0\nflights = 3\nmodel = \"" + kModel + "\"\n[fault]\nlambda = 1.5\n", "x.toml",
      ".");
  ASSERT_FALSE(r.ok());
  ASSERT_EQ(r.errors().size(), 1u);
  const Diagnostic& d = r.errors()[0];
  EXPECT_EQ(d.file, "x.toml");
  EXPECT_EQ(d.line, 7);
  EXPECT_EQ(d.column, 10);
  EXPECT_EQ(d.key, "fault.lambda");
  EXPECT_NE(d.rule.find("[0, 1]"), std::string::npos) << d.rule;
}

TEST(CampaignSpecTest, SpecHashIgnoresFormattingButNotValues) {
  const CampaignSpec a = Parse(Spec("lhs", 40));
  const CampaignSpec b = Parse("# a comment\n" + Spec("lhs", 40));
  const CampaignSpec c = Parse(Spec("lhs", 41));
  EXPECT_EQ(SpecHash(a), SpecHash(b));
  EXPECT_NE(SpecHash(a), SpecHash(c));
  // Writing a default explicitly does not change the resolved spec.
  EXPECT_EQ(SpecHash(a), SpecHash(Parse(Spec("lhs", 40, "[traces]\npolicy = \"none\"\n"))));
}

TEST(CampaignSpecTest, FlightSpecForIsDeterministicAndIndependentOfOrder) {
  for (const char* design : {"mc", "lhs", "sobol"}) {
    SCOPED_TRACE(design);
    const CampaignSpec s = Parse(Spec(design, 64));
    const Design d1 = MakeDesign(s);
    std::vector<std::string> forward;
    for (int i = 0; i < 64; ++i) forward.push_back(SampleFlight(s, d1, i).sampled_json);
    // A second design object, visited in a shuffled order, gives the same bits.
    const Design d2 = MakeDesign(s);
    std::vector<int> order(64);
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), std::mt19937(5));
    for (int i : order) {
      const SampledFlight f = SampleFlight(s, d2, i);
      EXPECT_EQ(f.sampled_json, forward[static_cast<std::size_t>(i)]);
      EXPECT_EQ(f.flight.seed, FlightSeed(99, i));
      EXPECT_EQ(f.flight.flight_index, i);
    }
  }
}

TEST(CampaignSpecTest, AppliedParametersEqualTheSampledOnes) {
  const CampaignSpec s = Parse(Spec("lhs", 200));
  const Design d = MakeDesign(s);
  for (int i = 0; i < 200; ++i) {
    const SampledFlight f = SampleFlight(s, d, i);
    EXPECT_EQ(AppliedParametersJson(f.flight), f.sampled_json) << i;
  }
}

TEST(CampaignSpecTest, StratifiedFactorsHitTheirSharesWithinOneFlight) {
  constexpr int kN = 400;
  const CampaignSpec s = Parse(Spec("lhs", kN));
  const Design d = MakeDesign(s);
  int fault_free = 0;
  std::map<int, int> actuator;
  std::map<model::FaultKind, int> kind;
  for (int i = 0; i < kN; ++i) {
    const FlightSpec f = FlightSpecFor(s, d, i);
    if (!f.fault.active()) {
      ++fault_free;
      continue;
    }
    ++actuator[f.fault.actuator];
    ++kind[f.fault.kind];
    EXPECT_GE(f.fault.effectiveness, 0.2);
    EXPECT_LE(f.fault.effectiveness, 1.0);
    EXPECT_GE(f.fault.onset_s, 2.0);
    EXPECT_LE(f.fault.onset_s, 20.0);
    EXPECT_GE(f.sensor_noise_scale, 0.5);
  }
  // Systematic sampling (design.h): each factor's count is within 1 of N p over all flights; the
  // actuator and kind factors are balanced over all N (fault-free flights included), so among the
  // faulty ones they are within the fault-free stratum's size.
  EXPECT_NEAR(fault_free, 0.1 * kN, 1.0);
  for (int a = 0; a < 4; ++a) EXPECT_NEAR(actuator[a], 0.9 * kN / 4, 0.1 * kN / 4 + 6) << a;
  EXPECT_NEAR(kind[model::FaultKind::kAbrupt], 0.75 * 0.9 * kN, 0.1 * kN);
}

TEST(CampaignSpecTest, DimsCountOnlyDispersedParameters) {
  const CampaignSpec s = Parse(Spec("sobol", 16));
  const DesignDims dims = DimsOf(s);
  EXPECT_EQ(dims.stratified, 3);   // fault-free share, actuator, kind
  EXPECT_EQ(dims.continuous, 7);   // time, λ, bias, noise, offset × 3
}

TEST(CampaignSpecTest, StuckAndHardOverFaultsHaveZeroEffectiveness) {
  const CampaignSpec s = Parse(
      "[campaign]\nname = \"m\"\nseed = 1\nflights = 8\nmodel = \"" + kModel +
      "\"\n[fault]\nactuator = \"back\"\nkind = { dist = \"choice\", values = [\"stuck\", \"hard_over\"] }\n"
      "hard_over_position = -1\nlambda = 0.5\n");
  const Design d = MakeDesign(s);
  for (int i = 0; i < 8; ++i) {
    const FlightSpec f = FlightSpecFor(s, d, i);
    EXPECT_EQ(f.fault.effectiveness, 0.0);
    if (f.fault.kind == model::FaultKind::kHardOver) {
      EXPECT_EQ(f.fault.bias, -1.0);
    }
  }
}

}  // namespace
}  // namespace shc::campaign
