// The search core (engine/campaign/search.h, search_run.h): NLopt finds a known maximum of an
// analytic objective of the fault coordinates through the very code that flies flights (the
// flight function replaced by a smooth stand-in); bisection on a known step; the flight objective's
// field access; bad [search] tables.

#include "engine/campaign/search_run.h"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "engine/campaign/stopping.h"

namespace shc::campaign {
namespace {

const std::string kModel = std::string(SHC_SOURCE_DIR) + "/campaigns/models/xcell60.toml";

std::string Spec(const std::string& search, const std::string& bias = "0.0") {
  return "[campaign]\nname = \"s\"\nseed = 5\nflights = 10\narms = [\"no_ftc\", \"shc\"]\nduration_s = 20.0\n"
         "model = \"" + kModel + "\"\n[fault]\nactuator = { dist = \"choice\", values = [\"left\", \"tail\"] }\n"
         "time_s = { dist = \"uniform\", min = 2.0, max = 15.0 }\nlambda = { dist = \"uniform\", min = 0.0, max = 1.0 }\n"
         "bias = " + bias + "\n[search]\n" + search;
}

Campaign LoadOrDie(const std::string& text) {
  Result<Campaign> c = LoadCampaignFromText(text, "s.toml", "");
  EXPECT_TRUE(c.ok()) << (c.ok() ? "" : FormatDiagnostics(c.errors()));
  return c.value();
}

// A smooth stand-in for a flight: max_tracking_error_m peaks at (λ, t) = (0.3712, 9.25) with
// value 2 + stratum; the no_ftc arm adds 0.5 (for the difference objective).
constexpr double kPeakLambda = 0.3712, kPeakOnset = 9.25;
FlightRecord Analytic(const SearchPoint& p, const std::string& arm) {
  FlightRecord r;
  const double dl = p.lambda - kPeakLambda, dt = (p.onset_s - kPeakOnset) / 10.0;
  r.max_tracking_error_m = 2.0 + p.actuator - (dl * dl + 0.5 * dt * dt + 0.3 * dl * dt) + (arm == "no_ftc" ? 0.5 : 0.0);
  r.outcome = p.lambda > 0.4321 ? FlightOutcome::kReachedGoal : FlightOutcome::kLostControl;
  return r;
}

// The analytic optimum is found to this accuracy (the 1e-6) by DIRECT-L + BOBYQA.
constexpr double kFound = 1e-6;

TEST(WorstCaseSearch, FindsTheKnownMaximumThroughTheFlightPath) {
  const Campaign c = LoadOrDie(Spec("mode = \"worst_case\"\nobjective = \"max_tracking_error_m\"\narm = \"shc\"\n"
                                    "evaluations = 400\n"));
  const SearchRunner runner(c, Analytic, 2);
  const WorstCaseResult w = runner.WorstCase(3);  // tail
  ASSERT_EQ(w.coordinates, (std::vector<std::string>{"fault.lambda", "fault.time_s"}));
  EXPECT_NEAR(w.optimum.x[0], kPeakLambda, kFound);
  EXPECT_NEAR(w.optimum.x[1], kPeakOnset, kFound);
  EXPECT_NEAR(w.optimum.value, 5.0, kFound);
  EXPECT_NEAR(w.worst.lambda, kPeakLambda, kFound);
  EXPECT_EQ(w.flights.size(), w.optimum.evaluations.size());  // one seed, one arm: one flight per call
  EXPECT_EQ(w.flights.front().iteration, 0);
  std::printf("DIRECT-L %s, local %s, %zu evaluations, x = (%.9f, %.9f)\n", w.optimum.global_termination.c_str(),
              w.optimum.local_termination.c_str(), w.optimum.evaluations.size(), w.optimum.x[0], w.optimum.x[1]);
}

TEST(WorstCaseSearch, DifferenceOfArmsAndMinimum) {
  const Campaign diff = LoadOrDie(Spec("mode = \"worst_case\"\nobjective = \"max_tracking_error_m\"\narm = \"no_ftc\"\n"
                                       "versus = \"shc\"\nseeds = 2\nevaluations = 60\n"));
  const WorstCaseResult d = SearchRunner(diff, Analytic, 1).WorstCase(0);
  EXPECT_NEAR(d.optimum.value, 0.5, 1e-12);  // the stand-in's arms differ by 0.5 everywhere
  EXPECT_EQ(d.flights.size(), 4 * d.optimum.evaluations.size());  // 2 seeds x 2 arms per call
  const Campaign low = LoadOrDie(Spec("mode = \"worst_case\"\nobjective = \"max_tracking_error_m\"\nsense = \"min\"\n"
                                      "coordinates = [\"fault.lambda\"]\nevaluations = 100\n"));
  const WorstCaseResult m = SearchRunner(low, Analytic, 1).WorstCase(0);
  // One coordinate, onset at its mean 8.5: the minimum over λ ∈ [0, 1] is at the far end λ = 1.
  EXPECT_NEAR(m.optimum.x[0], 1.0, kFound);
}

TEST(WorstCaseSearch, SameResultForAnyThreadCount) {
  const Campaign c = LoadOrDie(Spec("mode = \"worst_case\"\nobjective = \"max_tracking_error_m\"\nseeds = 3\n"
                                    "evaluations = 50\n"));
  const WorstCaseResult a = SearchRunner(c, Analytic, 1).WorstCase(0);
  const WorstCaseResult b = SearchRunner(c, Analytic, 2).WorstCase(0);
  ASSERT_EQ(a.optimum.evaluations.size(), b.optimum.evaluations.size());
  for (std::size_t i = 0; i < a.optimum.evaluations.size(); ++i) {
    EXPECT_EQ(a.optimum.evaluations[i].x, b.optimum.evaluations[i].x);
    EXPECT_EQ(a.optimum.evaluations[i].value, b.optimum.evaluations[i].value);
  }
}

TEST(BoundarySearch, BisectionFindsAKnownStepWithinTolerance) {
  const Campaign c = LoadOrDie(Spec("mode = \"boundary\"\nonsets_s = [3.0, 10.0]\nlambda_tolerance = 0.001\n"
                                    "seeds = 2\nactuators = [\"left\"]\n"));
  const std::vector<BoundaryResult> all = SearchRunner(c, Analytic, 2).Boundaries();
  ASSERT_EQ(all.size(), 4u);  // 1 stratum x 2 arms x 2 onsets
  for (const BoundaryResult& b : all) {
    ASSERT_EQ(b.per_seed.size(), 2u);
    for (const BisectionResult& r : b.per_seed) {
      ASSERT_TRUE(r.bracketed);
      EXPECT_LE(r.high - r.low, 0.001);
      EXPECT_NEAR(r.boundary, 0.4321, 0.0005);
    }
  }
}

TEST(BoundarySearch, UnbracketedIsReportedNotBisected) {
  const BisectionResult r = BisectBoundary([](double) { return true; }, 0.0, 1.0, 0.01);
  EXPECT_FALSE(r.bracketed);
  EXPECT_TRUE(r.survives_low);
  EXPECT_EQ(r.evaluations.size(), 2u);
}

TEST(SearchFlights, RecordFieldValues) {
  FlightRecord r;
  r.time_saturated_s = 1.5;
  r.replans = 3;
  EXPECT_TRUE(IsNumericRecordField("max_tracking_error_m"));
  EXPECT_FALSE(IsNumericRecordField("outcome"));
  EXPECT_FALSE(IsNumericRecordField("no_such_field"));
  EXPECT_EQ(RecordFieldValue(r, "time_saturated_s"), 1.5);
  EXPECT_EQ(RecordFieldValue(r, "replans"), 3.0);
  EXPECT_TRUE(std::isnan(RecordFieldValue(r, "min_clearance_m")));
}

// Each bad [search] value is one diagnostic naming its key.
void ExpectBad(const std::string& text, const std::string& key) {
  Result<CampaignSpec> spec = ParseCampaignSpec(text, "s.toml", "");
  ASSERT_FALSE(spec.ok()) << key;
  bool named = false;
  for (const Diagnostic& d : spec.errors()) named = named || d.key == key;
  EXPECT_TRUE(named) << key << ": " << FormatDiagnostics(spec.errors());
}

TEST(SearchSpecTable, BadInputNamesTheKey) {
  ExpectBad(Spec("mode = \"worst_case\"\nobjective = \"max_tracking_error_m\"\ncoordinates = [\"fault.bias\"]\n"),
            "search.coordinates");  // bias is a constant: not dispersed
  ExpectBad(Spec("mode = \"worst_case\"\nobjective = \"outcome\"\n"), "search.objective");
  ExpectBad(Spec("mode = \"worst_case\"\nobjective = \"wobble\"\n"), "search.objective");
  ExpectBad(Spec("mode = \"worst_case\"\n"), "search.objective");
  ExpectBad(Spec("mode = \"sideways\"\nobjective = \"replans\"\n"), "search.mode");
  ExpectBad(Spec("mode = \"boundary\"\n"), "search.onsets_s");
  ExpectBad(Spec("mode = \"boundary\"\nonsets_s = [30.0]\n"), "search.onsets_s");
  ExpectBad(Spec("mode = \"boundary\"\nonsets_s = [3.0]\nactuators = [\"back\"]\n"), "search.actuators");
  ExpectBad(Spec("mode = \"worst_case\"\nobjective = \"replans\"\narm = \"oracle_fdd\"\n"), "search.arm");
  ExpectBad(Spec("mode = \"worst_case\"\nobjective = \"replans\"\nfoo = 1\n"), "search.foo");
  ExpectBad(Spec("mode = \"worst_case\"\nobjective = \"replans\"\n") + "[stopping]\nrule = \"halfwidth(P(survive) <= 1\"\n",
            "stopping.rule");
}

}  // namespace
}  // namespace shc::campaign
