// A user's own diagnosis component, registered only in this test binary (CONTRIBUTING.md,
// "Adding a component"): "worst_case" takes the chapter's FDD isolation and, without waiting for
// identification, declares the isolated actuator lost (λ = 0), so the arm designs for the worst
// case as soon as it knows which servo failed. It flies a small campaign beside no_ftc.

#include <memory>

#include <gtest/gtest.h>

#include "engine/campaign/runner.h"
#include "engine/campaign/spec.h"
#include "engine/campaign/store.h"
#include "engine/fdd/diagnoser.h"
#include "engine/shc/components.h"
#include "engine/shc/flight.h"

namespace shc {
namespace {

// The component: the chapter's FDD for x̂ and isolation; condition λ = 0 on the isolated servo.
class WorstCase final : public Diagnosis {
 public:
  explicit WorstCase(const DiagnosisSetup& setup)
      : fdd_(*setup.context.fdd_model, setup.context.lnn, setup.spec.fdd) {
    fdd_.Reset(setup.start);
  }
  DiagnosisStep Step(const DiagnosisInput& in) override {
    const fdd::DiagnoserStep s = fdd_.Step(in.t, in.command, in.measurement);
    DiagnosisStep out;
    out.estimate = fdd_.ekf().state();
    out.statistic = s.detection.wssr;
    out.isolated = fdd_.bank().isolated();
    if (out.isolated >= 0) out.condition = FaultCondition{out.isolated, 0.0, std::nullopt, false};
    return out;
  }
  DiagnosisSummary Summary() const override {
    DiagnosisSummary d;
    d.detected = fdd_.detector().detected();
    d.t_alarm = fdd_.detector().alarm_time();
    d.t_detect = fdd_.detector().detect_time();
    d.isolated = fdd_.bank().isolated();
    d.lambda_hat = d.isolated >= 0 ? std::optional<double>(0.0) : std::nullopt;
    return d;
  }

 private:
  fdd::FaultDiagnoser fdd_;
};

std::shared_ptr<const ComponentRegistry> WithWorstCase() {
  auto registry = std::make_shared<ComponentRegistry>(ShippedComponents());
  registry->diagnosis.Add("worst_case", {}, [](const ComponentParams&, const DiagnosisSetup& setup) {
    return std::make_unique<WorstCase>(setup);
  });
  return registry;
}

constexpr const char* kSpec = R"([campaign]
name = "user-component"
seed = 7
flights = 8
design = "lhs"
arms = ["no_ftc"]
duration_s = 8.0
model = "campaigns/models/xcell60.toml"
[fault]
fault_free_share = 0.0
actuator = { dist = "choice", values = ["left", "right", "back", "tail"] }
time_s = 2.0
lambda = { dist = "uniform", min = 0.3, max = 0.6 }
)";

TEST(UserComponentTest, AComponentRegisteredInTheTestBinaryFliesACampaign) {
  Result<campaign::Campaign> loaded = campaign::LoadCampaignFromText(kSpec, "user.toml", SHC_SOURCE_DIR);
  ASSERT_TRUE(loaded.ok()) << loaded.errors().front().ToString();
  campaign::Campaign c = std::move(loaded.value());
  const ArmDefinition mine{"worst_case", {"worst_case", {}}, {"lmi_library", {}}, {"fixed", {}}};
  auto registry = WithWorstCase();
  ASSERT_TRUE(Validate(mine, *registry, "arms.worst_case").empty());
  EXPECT_FALSE(Validate(mine, ShippedComponents(), "arms.worst_case").empty());  // not shipped
  c.spec.arms.push_back(mine);
  FlightContext context = MakeFlightContext(c.params, c.lnn);
  ASSERT_TRUE(context.trim.converged);
  context.components = registry;
  campaign::MemorySink sink;
  campaign::RunOptions options;
  options.threads = 2;
  const Result<campaign::RunSummary> run = campaign::RunCampaign(c, context, &sink, options);
  ASSERT_TRUE(run.ok());
  EXPECT_EQ(run.value().committed, 16);
  EXPECT_TRUE(run.value().errors.empty());
  int isolated = 0, differ = 0;
  for (std::int64_t i = 0; i < 8; ++i) {
    const FlightRecord& own = sink.committed().at(campaign::FlightKey{i, "worst_case"});
    const FlightRecord& base = sink.committed().at(campaign::FlightKey{i, "no_ftc"});
    EXPECT_EQ(own.outcome == FlightOutcome::kError, false) << own.message;
    // Common random numbers: the same FDD sees the same flight until the arm acts.
    EXPECT_EQ(own.t_detect, base.t_detect);
    if (own.isolated_actuator >= 0) {
      ++isolated;
      EXPECT_EQ(own.lambda_hat, std::optional<double>(0.0));
      differ += own.final_position_error_m != base.final_position_error_m ? 1 : 0;
    }
  }
  EXPECT_GT(isolated, 0);
  EXPECT_GT(differ, 0);  // the redesign changed those flights
}

}  // namespace
}  // namespace shc
