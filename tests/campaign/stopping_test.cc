// The stopping rule (engine/campaign/stopping.h): its grammar, what it compares, and the tally
// that counts outcomes of the flights [0, L) only, whatever order they were written in.

#include "engine/campaign/stopping.h"

#include <gtest/gtest.h>

namespace shc::campaign {
namespace {

const std::vector<std::string> kArms{"shc", "no_ftc", "my-arm"};

StoppingRule Parse(const std::string& text) {
  Result<StoppingRule> rule = ParseStoppingRule(text, kArms, Diagnostic{"s.toml", 3, 1, "stopping.rule", ""});
  EXPECT_TRUE(rule.ok()) << text << ": " << (rule.ok() ? "" : FormatDiagnostics(rule.errors()));
  return rule.ok() ? rule.value() : StoppingRule{};
}

TEST(StoppingRule, Grammar) {
  const StoppingRule a = Parse("halfwidth(P(survive), arm=no_ftc) <= 0.01");
  EXPECT_EQ(a.bound, StopBound::kHalfwidth);
  EXPECT_EQ(a.event, StopEvent::kSurvive);
  EXPECT_EQ(a.arm, "no_ftc");
  EXPECT_EQ(a.comparison, StopComparison::kLessEqual);
  EXPECT_EQ(a.threshold, 0.01);
  const StoppingRule b = Parse("  lower ( P ( fail ) ) >0.2");
  EXPECT_EQ(b.bound, StopBound::kLower);
  EXPECT_EQ(b.event, StopEvent::kFail);
  EXPECT_EQ(b.arm, "shc");  // the first arm
  EXPECT_EQ(b.comparison, StopComparison::kGreater);
  EXPECT_EQ(Parse("width(P(survive), arm = my-arm) < 0.1").arm, "my-arm");  // arm names may hold '-'
}

TEST(StoppingRule, BrokenRulesNameTheKey) {
  for (const char* text : {"", "halfwidth(P(survive) <= 0.01", "halfwidth(P(win)) <= 0.1", "size(P(survive)) < 1",
                           "halfwidth(P(survive)) = 0.1", "halfwidth(P(survive)) <= 2", "halfwidth(P(survive)) <= 0.1 x",
                           "upper(P(fail), arm=oracle_fdd) < 0.1"}) {
    Result<StoppingRule> rule = ParseStoppingRule(text, kArms, Diagnostic{"s.toml", 3, 1, "stopping.rule", ""});
    ASSERT_FALSE(rule.ok()) << text;
    EXPECT_EQ(rule.errors().front().key, "stopping.rule");
    EXPECT_EQ(rule.errors().front().line, 3);
  }
}

TEST(StoppingRule, ComparesTheNamedBound) {
  // [0.5, 0.75]: half-width 0.125, width 0.25, all exact in binary.
  EXPECT_TRUE(RuleMet(Parse("halfwidth(P(survive)) <= 0.125"), 0.5, 0.75));
  EXPECT_FALSE(RuleMet(Parse("halfwidth(P(survive)) < 0.125"), 0.5, 0.75));
  EXPECT_FALSE(RuleMet(Parse("width(P(survive)) < 0.25"), 0.5, 0.75));
  EXPECT_TRUE(RuleMet(Parse("width(P(survive)) <= 0.25"), 0.5, 0.75));
  EXPECT_TRUE(RuleMet(Parse("lower(P(survive)) >= 0.5"), 0.5, 0.75));
  EXPECT_FALSE(RuleMet(Parse("lower(P(survive)) > 0.5"), 0.5, 0.75));
  EXPECT_TRUE(RuleMet(Parse("upper(P(fail)) < 0.76"), 0.5, 0.75));
}

TEST(OutcomeTally, CountsOnlyFlightsBelowTheLimitPerArm) {
  MemorySink sink;
  OutcomeTally tally(&sink);
  for (std::int64_t i : {4, 0, 3, 1, 2}) {  // any completion order
    for (const char* arm : {"shc", "no_ftc"}) {
      FlightRecord r;
      r.flight_index = i;
      r.arm = arm;
      r.outcome = (i % 2 == 0) == (std::string(arm) == "shc") ? FlightOutcome::kReachedGoal : FlightOutcome::kLostControl;
      ASSERT_TRUE(tally.Write(r).ok());
    }
  }
  const OutcomeTally::Count shc = tally.CountEvents("shc", StopEvent::kSurvive, 4);  // flights 0..3: 0, 2 survive
  EXPECT_EQ(shc.n, 4u);
  EXPECT_EQ(shc.k, 2u);
  const OutcomeTally::Count fail = tally.CountEvents("no_ftc", StopEvent::kFail, 5);  // 0, 2, 4 fail
  EXPECT_EQ(fail.n, 5u);
  EXPECT_EQ(fail.k, 3u);
  EXPECT_EQ(tally.CountEvents("oracle_fdd", StopEvent::kSurvive, 5).n, 0u);
}

}  // namespace
}  // namespace shc::campaign
