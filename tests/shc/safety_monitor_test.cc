// The safety monitor on hand-built traces: survival, mission and recovery (docs/outcomes.md).

#include "engine/shc/safety_monitor.h"

#include <cmath>
#include <functional>

#include <gtest/gtest.h>

namespace shc {
namespace {

constexpr double kTs = 0.02;  // the control period the traces are sampled at [s]

SafetyThresholds Hover() {
  SafetyThresholds t;  // today's values: 0.5 m goal and recovery tolerance, 15 m corridor, 2 s hold
  t.deadline_s = 30.0;
  return t;
}

// Feeds samples every kTs from 0 to `end_s` with the position north of the hover point given by
// `north(t)` (the reference is the hover point, the origin).
void Fly(SafetyMonitor* monitor, double end_s, const std::function<double(double)>& north,
         const std::function<bool(double)>& saturated = [](double) { return false; }) {
  const int n = static_cast<int>(std::lround(end_s / kTs));
  for (int k = 1; k <= n; ++k) {
    SafetySample s;
    s.t_s = k * kTs;
    s.position = Vector3d(north(s.t_s), 0.0, 0.0);
    s.saturated = saturated(s.t_s);
    monitor->Step(s);
  }
}

TEST(SafetyMonitorTest, LeavingTheCorridorAndComingBackIsNotSurvived) {
  SafetyMonitor m(Hover(), {Vector3d::Zero()}, {}, 10.0);
  // 16 m off (corridor 15 m) between 12 and 13 s, back on the hover point from 20 s on.
  Fly(&m, 30.0, [](double t) { return t < 12.0 ? 0.0 : t < 13.0 ? 16.0 : t < 20.0 ? 3.0 : 0.0; });
  const SafetyVerdict v = m.Verdict(FlightOutcome::kReachedGoal);
  EXPECT_FALSE(v.survived);
  EXPECT_FALSE(v.mission_complete) << "a mission needs survival";
  EXPECT_EQ(v.violation, "corridor");
  ASSERT_TRUE(v.t_unsafe_s.has_value());
  EXPECT_NEAR(*v.t_unsafe_s, 12.0, 1e-9);
  ASSERT_TRUE(v.recovered.has_value());
  EXPECT_FALSE(*v.recovered) << "back on the reference, but the flight was not survived";
  ASSERT_TRUE(v.max_deviation_after_fault_m.has_value());
  EXPECT_DOUBLE_EQ(*v.max_deviation_after_fault_m, 16.0);
}

TEST(SafetyMonitorTest, HoverSixTenthsOffAtTheEndSurvivesWithoutMissionOrRecovery) {
  SafetyMonitor m(Hover(), {Vector3d::Zero()}, {}, 10.0);
  Fly(&m, 30.0, [](double t) { return t < 10.0 ? 0.0 : t < 15.0 ? 4.0 : 0.6; });
  const SafetyVerdict v = m.Verdict(FlightOutcome::kTimeout);
  EXPECT_TRUE(v.survived);
  EXPECT_FALSE(v.mission_complete);
  ASSERT_TRUE(v.recovered.has_value());
  EXPECT_FALSE(*v.recovered);
  EXPECT_FALSE(v.t_recover_s.has_value());
  EXPECT_FALSE(v.t_unsafe_s.has_value());
  EXPECT_EQ(v.violation, "");
  EXPECT_DOUBLE_EQ(*v.max_deviation_after_fault_m, 4.0);
}

TEST(SafetyMonitorTest, RecoveryHeldForTheHoldTimeGivesTheTimeToRecover) {
  SafetyMonitor m(Hover(), {Vector3d::Zero()}, {}, 10.0);
  // Out 3 m at 10 s, briefly back at 14 s (1 s, shorter than the 2 s hold), out again, back at
  // 17.5 s for good: the time to recover is 17.5 − 10 = 7.5 s.
  Fly(&m, 30.0, [](double t) {
    return t < 10.0 ? 0.0 : t < 14.0 ? 3.0 : t < 15.0 ? 0.2 : t < 17.5 - 1e-9 ? 2.0 : 0.1;
  });
  const SafetyVerdict v = m.Verdict(FlightOutcome::kReachedGoal);
  EXPECT_TRUE(v.survived);
  EXPECT_TRUE(v.mission_complete);
  ASSERT_TRUE(v.recovered.has_value());
  EXPECT_TRUE(*v.recovered);
  ASSERT_TRUE(v.t_recover_s.has_value());
  EXPECT_NEAR(*v.t_recover_s, 7.5, 1e-9);
}

TEST(SafetyMonitorTest, ARunShorterThanTheHoldTimeIsNotARecovery) {
  SafetyMonitor m(Hover(), {Vector3d::Zero()}, {}, 10.0);
  Fly(&m, 30.0, [](double t) { return t < 10.0 ? 0.0 : t < 28.5 ? 3.0 : 0.1; });  // 1.5 s < 2 s
  const SafetyVerdict v = m.Verdict(FlightOutcome::kReachedGoal);
  EXPECT_TRUE(v.survived);
  EXPECT_TRUE(v.mission_complete) << "the mission has no hold time";
  EXPECT_FALSE(*v.recovered);
}

TEST(SafetyMonitorTest, TheDeadlineBoundsWhenTheGoalMustBeReached) {
  SafetyThresholds limits = Hover();
  limits.deadline_s = 20.0;
  SafetyMonitor late(limits, {Vector3d::Zero()}, {}, 10.0);
  Fly(&late, 30.0, [](double t) { return t < 10.0 ? 0.0 : t < 25.0 ? 3.0 : 0.0; });
  EXPECT_FALSE(late.Verdict(FlightOutcome::kReachedGoal).mission_complete) << "goal regained at 25 s > 20 s";
  SafetyMonitor early(limits, {Vector3d::Zero()}, {}, 10.0);
  Fly(&early, 30.0, [](double t) { return t < 10.0 ? 0.0 : t < 19.0 ? 3.0 : 0.0; });
  EXPECT_TRUE(early.Verdict(FlightOutcome::kReachedGoal).mission_complete);
}

TEST(SafetyMonitorTest, SaturationIsUnrecoveredOnlyWhenItLastsTheWindowToTheEnd) {
  SafetyMonitor recovered(Hover(), {Vector3d::Zero()}, {}, 10.0);
  Fly(&recovered, 30.0, [](double) { return 0.0; }, [](double t) { return t > 10.0 && t < 20.0; });
  EXPECT_TRUE(recovered.Verdict(FlightOutcome::kReachedGoal).survived) << "10 s clipped, then free";
  SafetyMonitor stuck(Hover(), {Vector3d::Zero()}, {}, 10.0);
  Fly(&stuck, 30.0, [](double) { return 0.0; }, [](double t) { return t > 27.01; });
  const SafetyVerdict v = stuck.Verdict(FlightOutcome::kReachedGoal);
  EXPECT_FALSE(v.survived);
  EXPECT_EQ(v.violation, "saturation");
  EXPECT_NEAR(*v.t_unsafe_s, 27.02 + 2.0, 1e-9);
}

TEST(SafetyMonitorTest, AttitudeRotorSpeedCollisionAndNonFiniteStatesAreLosses) {
  auto judge = [](const std::function<void(SafetySample*)>& edit) {
    SafetyMonitor m(Hover(), {Vector3d::Zero(), Vector3d(20.0, 0.0, 0.0)}, {{Vector3d(10.0, 3.0, 0.0), 1.0}},
                    std::nullopt);
    SafetySample s;
    s.t_s = 1.0;
    s.position = Vector3d(5.0, 0.0, 0.0);
    m.Step(s);
    s.t_s = 2.0;
    edit(&s);
    m.Step(s);
    return m.Verdict(FlightOutcome::kTimeout);
  };
  EXPECT_TRUE(judge([](SafetySample*) {}).survived);
  EXPECT_EQ(judge([](SafetySample* s) { s->euler(1) = -1.01; }).violation, "attitude");
  EXPECT_EQ(judge([](SafetySample* s) { s->rotor_speed_fraction = 0.59; }).violation, "rotor_speed");
  EXPECT_EQ(judge([](SafetySample* s) { s->position = Vector3d(10.0, 2.5, 0.0); }).violation, "collision");
  EXPECT_EQ(judge([](SafetySample* s) { s->position(2) = std::nan(""); }).violation, "non_finite");
  // 14 m beside the middle of a 20 m path is inside the 15 m corridor; 16 m is not.
  EXPECT_TRUE(judge([](SafetySample* s) { s->position = Vector3d(5.0, -14.0, 0.0); }).survived);
  EXPECT_EQ(judge([](SafetySample* s) { s->position = Vector3d(5.0, -16.0, 0.0); }).violation, "corridor");
  const SafetyVerdict fault_free = judge([](SafetySample*) {});
  EXPECT_FALSE(fault_free.recovered.has_value());
  EXPECT_FALSE(fault_free.max_deviation_after_fault_m.has_value());
}

TEST(SafetyMonitorTest, TheFaultsPlaceOnThePathIsTheArcLengthFractionAtOnset) {
  SafetyMonitor m(Hover(), {Vector3d::Zero(), Vector3d(10.0, 0.0, 0.0), Vector3d(10.0, 10.0, 0.0)}, {}, 10.0);
  // Along the path at 1 m/s: at the first sample at or after 10 s, 10.0 m (+ ≤ one period) of 20 m.
  Fly(&m, 20.0, [](double t) { return std::min(t, 10.0); });
  const SafetyVerdict v = m.Verdict(FlightOutcome::kTimeout);
  ASSERT_TRUE(v.fault_path_fraction.has_value());
  EXPECT_NEAR(*v.fault_path_fraction, 0.5, 1e-9);
  SafetyMonitor hover(Hover(), {Vector3d::Zero()}, {}, 10.0);
  Fly(&hover, 20.0, [](double) { return 0.0; });
  EXPECT_FALSE(hover.Verdict(FlightOutcome::kTimeout).fault_path_fraction.has_value()) << "no path to be on";
}

TEST(SafetyMonitorTest, AFlightTheEnvelopeEndedIsNotSurvived) {
  SafetyMonitor m(Hover(), {Vector3d::Zero()}, {}, std::nullopt);
  Fly(&m, 5.0, [](double) { return 0.0; });
  for (FlightOutcome o : {FlightOutcome::kLostControl, FlightOutcome::kCollision,
                          FlightOutcome::kSaturatedUnrecovered, FlightOutcome::kError}) {
    const SafetyVerdict v = m.Verdict(o);
    EXPECT_FALSE(v.survived) << FlightOutcomeName(o);
    EXPECT_EQ(v.violation, std::string("outcome ") + FlightOutcomeName(o));
  }
  EXPECT_TRUE(m.Verdict(FlightOutcome::kTimeout).survived);
}

TEST(SafetyMonitorTest, AbsentLimitsTakeTheFlightsEnvelopeAndScene) {
  FlightSpec spec;
  spec.duration_s = 42.0;
  spec.scene.goal_tolerance_m = 0.8;
  spec.max_path_deviation_m = 12.0;
  spec.max_attitude_rad = 0.7;
  spec.saturation_window_s = 3.0;
  spec.safety.hold_time_s = 1.5;
  const SafetyThresholds t = SafetyThresholdsFor(spec);
  EXPECT_EQ(t.goal_tolerance_m, 0.8);
  EXPECT_EQ(t.deadline_s, 42.0);
  EXPECT_EQ(t.corridor_half_width_m, 12.0);
  EXPECT_EQ(t.max_attitude_rad, 0.7);
  EXPECT_EQ(t.min_rotor_speed_fraction, 0.6);
  EXPECT_EQ(t.saturation_window_s, 3.0);
  EXPECT_EQ(t.recovery_tolerance_m, 0.8);
  EXPECT_EQ(t.hold_time_s, 1.5);
}

}  // namespace
}  // namespace shc
