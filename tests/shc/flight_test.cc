// The SHC flight: determinism, arms with common random numbers, outcomes.

#include "engine/shc/flight.h"

#include <cstring>

#include <gtest/gtest.h>

#include "tests/support/shared_fixtures.h"

namespace shc {
namespace {

class FlightTest : public ::testing::Test {
 protected:
  static const FlightContext& context() { return test::DefaultFlightContext(); }
  static FlightSpec HoverWithLeftFault(double onset) {
    FlightSpec s;
    s.fdd = fdd::DefaultDiagnoserOptions(context().params);
    s.duration_s = onset + 10.0;
    s.fault.actuator = 0;
    s.fault.kind = model::FaultKind::kAbrupt;
    s.fault.effectiveness = 0.6;
    s.fault.onset_s = onset;
    s.trace_every = 5;
    return s;
  }
};

TEST_F(FlightTest, SameSpecAndSeedGiveTheSameRecordAndTrace) {
  const FlightSpec s = HoverWithLeftFault(5.0);
  const FlightResult a = Fly(context(), s, Arm::kShc);
  const FlightResult b = Fly(context(), s, Arm::kShc);
  EXPECT_EQ(a.record.outcome, b.record.outcome);
  EXPECT_EQ(a.record.t_detect, b.record.t_detect);
  EXPECT_EQ(a.record.lambda_hat, b.record.lambda_hat);
  EXPECT_EQ(a.record.final_position_error_m, b.record.final_position_error_m);
  ASSERT_EQ(a.trace.size(), b.trace.size());
  for (std::size_t i = 0; i < a.trace.size(); ++i) {
    EXPECT_EQ(std::memcmp(a.trace[i].position.data(), b.trace[i].position.data(), 3 * sizeof(double)), 0) << i;
  }
  // A different seed changes the noise, hence the result bits.
  FlightSpec other = s;
  other.seed = 2;
  EXPECT_NE(Fly(context(), other, Arm::kShc).record.final_position_error_m, a.record.final_position_error_m);
}

TEST_F(FlightTest, ArmsShareTheNoiseUntilTheyDiffer) {
  // Common random numbers: before the fault every arm flies the same bits.
  const FlightSpec s = HoverWithLeftFault(5.0);
  const FlightResult shc = Fly(context(), s, Arm::kShc);
  const FlightResult no_ftc = Fly(context(), s, Arm::kNoFtc);
  ASSERT_FALSE(shc.trace.empty());
  for (std::size_t i = 0; i < shc.trace.size() && shc.trace[i].t < 5.0; ++i) {
    EXPECT_EQ(shc.trace[i].position, no_ftc.trace[i].position) << shc.trace[i].t;
  }
  EXPECT_EQ(shc.record.arm, "shc");
  EXPECT_EQ(no_ftc.record.arm, "no_ftc");
}

TEST_F(FlightTest, HoverFaultIsDetectedAfterOnsetAndTheFlightSurvives) {
  const FlightResult r = Fly(context(), HoverWithLeftFault(5.0), Arm::kReconfigOnly);
  EXPECT_TRUE(r.record.detected);
  EXPECT_FALSE(r.record.false_alarm);
  ASSERT_TRUE(r.record.t_detect.has_value());
  EXPECT_GE(*r.record.t_detect, 5.0);
  EXPECT_EQ(r.record.isolated_actuator, 0);
  EXPECT_EQ(r.record.fault_actuator, 0);
  EXPECT_NE(r.record.outcome, FlightOutcome::kLostControl);
}

TEST_F(FlightTest, FaultFreeHoverReachesItsGoal) {
  FlightSpec s = HoverWithLeftFault(5.0);
  s.fault = model::ActuatorFault{};
  const FlightResult r = Fly(context(), s, Arm::kShc);
  EXPECT_EQ(r.record.outcome, FlightOutcome::kReachedGoal) << r.record.message;
  EXPECT_FALSE(r.record.t_fault.has_value());
  EXPECT_LT(*r.record.final_position_error_m, 0.1);
}

TEST_F(FlightTest, ObstacleOnTheStartIsACollision) {
  FlightSpec s = HoverWithLeftFault(5.0);
  s.scene.obstacles = {SphereObstacle{Vector3d(0, 0, 0), 0.5}};
  const FlightResult r = Fly(context(), s, Arm::kShc);
  EXPECT_EQ(r.record.outcome, FlightOutcome::kCollision);
  ASSERT_TRUE(r.record.min_clearance_m.has_value());
  EXPECT_LT(*r.record.min_clearance_m, 0.0);
}

TEST_F(FlightTest, InfeasibleControllerIsAnOutcomeNotACrash) {
  FlightContext broken = context();
  broken.controllers = [](const Vector<5>&) {
    ControllerDesign d;
    d.message = "test: no design";
    return d;
  };
  const FlightResult r = Fly(broken, HoverWithLeftFault(5.0), Arm::kShc);
  EXPECT_EQ(r.record.outcome, FlightOutcome::kInfeasibleSynthesis);
  EXPECT_EQ(r.record.message, "test: no design");
}

}  // namespace
}  // namespace shc
