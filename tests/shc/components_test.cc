// The arm components: the registry's rules, the shipped arms as compositions, the oracle's
// timing, and the joint state–health diagnosis on the §7.1 fault.

#include "engine/shc/components.h"

#include <cmath>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "engine/campaign/spec.h"
#include "engine/control/helicopter_synthesis.h"
#include "engine/shc/flight.h"
#include "tests/support/compare.h"
#include "tests/support/shared_fixtures.h"

namespace shc {
namespace {

TEST(ComponentRegistryTest, ShippedArmsAreTheChaptersFourCompositions) {
  const ComponentRegistry& registry = ShippedComponents();
  for (std::string_view name : kShippedArmNames) {
    const std::optional<ArmDefinition> arm = ShippedArm(name);
    ASSERT_TRUE(arm.has_value()) << name;
    EXPECT_EQ(arm->name, name);
    EXPECT_TRUE(Validate(*arm, registry, "arms.x").empty()) << name;
  }
  EXPECT_EQ(ShippedArm("shc")->diagnosis.name, "ekf_lnn");
  EXPECT_EQ(ShippedArm("shc")->planning.name, "isbp_replan");
  EXPECT_EQ(ShippedArm("reconfig_only")->planning.name, "fixed");
  EXPECT_EQ(ShippedArm("no_ftc")->reconfiguration.name, "none");
  EXPECT_EQ(ShippedArm("oracle_fdd")->diagnosis.name, "oracle");
  EXPECT_FALSE(ShippedArm("shc ").has_value());
  EXPECT_EQ(registry.diagnosis.Names(), "ekf_lnn, joint_ekf, none, oracle");
  EXPECT_EQ(registry.reconfiguration.Names(), "lmi_library, none");
  EXPECT_EQ(registry.planning.Names(), "fixed, isbp_replan");
}

TEST(ComponentRegistryTest, UnknownComponentsAndParametersAreNamedByKey) {
  ArmDefinition arm{"late", {"oracle", {{"delay_s", 0.5}}}, {"lmi_library", {}}, {"isbp_replan", {}}};
  EXPECT_TRUE(Validate(arm, ShippedComponents(), "arms.late").empty());
  arm.diagnosis.params["delay"] = 1.0;   // not a parameter of oracle
  arm.reconfiguration.name = "lmi";      // not a component
  arm.planning.params["delay_s"] = 1.0;  // isbp_replan takes none
  const std::vector<ArmProblem> problems = Validate(arm, ShippedComponents(), "arms.late");
  ASSERT_EQ(problems.size(), 3u);
  EXPECT_EQ(problems[0].key, "arms.late.diagnosis.delay");
  EXPECT_EQ(problems[1].key, "arms.late.reconfiguration");
  EXPECT_NE(problems[1].message.find("lmi_library"), std::string::npos) << problems[1].message;
  EXPECT_EQ(problems[2].key, "arms.late.planning.delay_s");
  arm = ArmDefinition{"late", {"oracle", {{"delay_s", -1.0}}}, {"none", {}}, {"fixed", {}}};
  ASSERT_EQ(Validate(arm, ShippedComponents(), "arms.late").size(), 1u);
  EXPECT_EQ(Validate(arm, ShippedComponents(), "arms.late")[0].key, "arms.late.diagnosis.delay_s");
}

TEST(ComponentRegistryTest, ARegistryCopyTakesNewComponentsAndRefusesDuplicates) {
  ComponentRegistry mine = ShippedComponents();
  mine.planning.Add("mine", {}, MakeFixedPlanner);
  EXPECT_NE(mine.planning.Find("mine"), nullptr);
  EXPECT_EQ(ShippedComponents().planning.Find("mine"), nullptr);
  EXPECT_ANY_THROW(mine.planning.Add("fixed", {}, MakeFixedPlanner));
}

class ComponentFlightTest : public ::testing::Test {
 protected:
  static const FlightContext& context() { return test::DefaultFlightContext(); }
};

// The oracle reports exactly the true condition from the first period at or after onset + delay.
TEST_F(ComponentFlightTest, OracleReportsTheTrueFaultAtOnsetPlusDelay) {
  FlightSpec spec;
  spec.fdd = fdd::DefaultDiagnoserOptions(context().params);
  spec.fault = {.actuator = 2, .kind = model::FaultKind::kAbrupt, .onset_s = 3.01, .effectiveness = 0.37, .bias = 0.05};
  const fdd::State start = context().fdd_model->trim_state();
  const double ts = context().params.integration.control_period_s;
  for (const double delay : {0.0, 0.25, 0.5, 1.0, 2.0}) {
    const std::unique_ptr<Diagnosis> oracle = ShippedComponents().diagnosis.Make(
        ComponentRef{"oracle", {{"delay_s", delay}}}, DiagnosisSetup{context(), spec, start});
    const fdd::Input command = context().fdd_model->trim_input();
    const model::Measurement y = model::Measurement::Zero();
    const Vector<5> servos = context().trim.servos;
    double first = kAbsent;
    for (int k = 0; k < 400 && std::isnan(first); ++k) {
      const double t = k * ts;
      const DiagnosisStep step = oracle->Step(DiagnosisInput{t, command, y, spec.fault, servos});
      if (!step.condition) continue;
      first = t;
      EXPECT_EQ(step.condition->actuator, 2);
      EXPECT_EQ(step.condition->effectiveness, 0.37);
      ASSERT_TRUE(step.condition->bias.has_value());
      EXPECT_EQ(*step.condition->bias, 0.05);
      EXPECT_TRUE(step.condition->known);
    }
    // The first period t_k = k Ts with t_k ≥ onset + delay.
    const double expected = std::ceil((spec.fault.onset_s + delay) / ts - 1e-9) * ts;
    EXPECT_NEAR(first, expected, 1e-12) << "delay " << delay;
    EXPECT_GE(first, spec.fault.onset_s + delay);
    EXPECT_LT(first - ts, spec.fault.onset_s + delay);
  }
}

// A stuck fault: the oracle's bias is the servo position the plant holds at that moment.
TEST_F(ComponentFlightTest, OracleOfAStuckFaultHoldsTheServoPosition) {
  FlightSpec spec;
  spec.fdd = fdd::DefaultDiagnoserOptions(context().params);
  spec.fault = {.actuator = 1, .kind = model::FaultKind::kStuck, .onset_s = 1.0};
  const std::unique_ptr<Diagnosis> oracle = ShippedComponents().diagnosis.Make(
      ComponentRef{"oracle", {}}, DiagnosisSetup{context(), spec, context().fdd_model->trim_state()});
  Vector<5> servos = context().trim.servos;
  servos(1) = 0.123;
  const DiagnosisStep step = oracle->Step(DiagnosisInput{1.0, context().fdd_model->trim_input(),
                                                         model::Measurement::Zero(), spec.fault, servos});
  ASSERT_TRUE(step.condition.has_value());
  EXPECT_EQ(step.condition->effectiveness, 0.0);
  EXPECT_EQ(*step.condition->bias, 0.123);
}

// The shipped enum arms and their compositions fly the same flight bit for bit.
TEST_F(ComponentFlightTest, EnumArmsAndTheirCompositionsFlyTheSame) {
  FlightSpec spec;
  spec.fdd = fdd::DefaultDiagnoserOptions(context().params);
  spec.duration_s = 14.0;
  spec.fault = {.actuator = 0, .kind = model::FaultKind::kAbrupt, .onset_s = 4.0, .effectiveness = 0.5};
  for (const Arm arm : {Arm::kShc, Arm::kNoFtc, Arm::kOracleFdd}) {
    const FlightResult a = Fly(context(), spec, arm);
    const FlightResult b = Fly(context(), spec, *ShippedArm(ArmName(arm)));
    EXPECT_EQ(a.record.final_position_error_m, b.record.final_position_error_m) << ArmName(arm);
    EXPECT_EQ(a.record.t_detect, b.record.t_detect) << ArmName(arm);
    EXPECT_EQ(a.record.arm, ArmName(arm));
  }
}

// §7.1 (campaigns/paper-7-1.toml: left actuator, λ = 0.6, abrupt at 20 s, hover) with the joint
// state–health EKF as the diagnosis of an shc-like arm (lmi designs from the library, ISBP):
// λ̂ of the isolated actuator is within ±0.05 of 0.6 from 3 s after onset to the end.
TEST(JointEkfComponentTest, LambdaHatWithinFiveHundredthsOfTheTruthThreeSecondsAfterOnsetOnSection71) {
  Result<campaign::Campaign> loaded = campaign::LoadCampaign(test::SourcePath("campaigns/paper-7-1.toml"));
  ASSERT_TRUE(loaded.ok());
  const campaign::Campaign& c = loaded.value();
  FlightContext context = MakeFlightContext(c.params, c.lnn);
  ASSERT_TRUE(context.trim.converged);
  UseControllerLibrary(&context, std::make_shared<control::ControllerLibrary>(control::MakeHoverDesignBasis(c.params),
                                                                              control::LibraryOptions{}, nullptr));
  FlightSpec spec = campaign::FlightSpecFor(c.spec, campaign::MakeDesign(c.spec), 0);
  spec.trace_every = 1;
  ASSERT_EQ(spec.fault.actuator, 0);
  ASSERT_EQ(spec.fault.effectiveness, 0.6);
  const ArmDefinition arm{"joint", {"joint_ekf", {}}, {"lmi_library", {}}, {"isbp_replan", {}}};
  const FlightResult r = Fly(context, spec, arm);
  EXPECT_EQ(r.record.arm, "joint");
  ASSERT_TRUE(r.record.t_detect.has_value());
  EXPECT_GT(*r.record.t_detect, spec.fault.onset_s);
  EXPECT_EQ(r.record.isolated_actuator, 0);
  int checked = 0;
  double worst = 0.0;
  for (const TraceRow& row : r.trace) {
    if (row.t < spec.fault.onset_s + 3.0) continue;
    ++checked;
    worst = std::max(worst, std::abs(row.lambda_hat - 0.6));
  }
  EXPECT_GT(checked, 1000);
  EXPECT_LE(worst, 0.05) << "max |λ̂ − 0.6| from onset + 3 s";
  RecordProperty("max_abs_lambda_error_from_onset_plus_3s", std::to_string(worst));
  RecordProperty("t_detect_minus_onset_s", std::to_string(*r.record.t_detect - spec.fault.onset_s));
  ASSERT_TRUE(r.record.lambda_hat.has_value());
  EXPECT_NEAR(*r.record.lambda_hat, 0.6, 0.05);
}

}  // namespace
}  // namespace shc
