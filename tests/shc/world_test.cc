// Flights in a world (engine/shc/world.h): the plant gets the dispersed parameters and the wind,
// the FDD and the designs do not; trim in the wind; turbulence from its own stream; no trim is an
// outcome.

#include <cmath>

#include <gtest/gtest.h>

#include "engine/model/canonical.h"
#include "engine/model/plant.h"
#include "engine/shc/flight.h"
#include "tests/support/shared_fixtures.h"

namespace shc {
namespace {

class WorldFlightTest : public ::testing::Test {
 protected:
  static const FlightContext& context() { return test::DefaultFlightContext(); }
  static FlightSpec FaultFreeHover(double duration_s = 10.0) {
    FlightSpec s;
    s.fdd = fdd::DefaultDiagnoserOptions(context().params);
    s.duration_s = duration_s;
    s.trace_every = 1;
    return s;
  }
};

TEST_F(WorldFlightTest, DispersedMassReachesThePlantOnly) {
  const std::string model_hash = context().model_hash;
  const fdd::State fdd_trim = context().fdd_model->trim_state();
  FlightSpec s = FaultFreeHover();
  s.world.plant = {{"body.mass_kg", 8.9}, {"body.cg_offset_x_m", 0.01}};
  const FlightResult heavy = Fly(context(), s, Arm::kShc);
  EXPECT_EQ(heavy.plant_parameters.body.mass_kg, 8.9);
  EXPECT_EQ(heavy.plant_parameters.body.cg_offset_x_m, 0.01);
  EXPECT_NE(model::ModelHash(heavy.plant_parameters), model_hash);
  // The FDD's model and the designs' model are the nominal ones, before and after the flight.
  EXPECT_EQ(context().params.body.mass_kg, 8.2);
  EXPECT_EQ(model::ModelHash(context().params), model_hash);
  EXPECT_EQ(context().fdd_model->trim_state(), fdd_trim);
  // ... and the heavier plant flies differently from the nominal one with the same noise.
  const FlightResult nominal = Fly(context(), FaultFreeHover(), Arm::kShc);
  EXPECT_NE(heavy.record.final_position_error_m, nominal.record.final_position_error_m);
  EXPECT_EQ(heavy.record.outcome, FlightOutcome::kReachedGoal) << heavy.record.message;
}

// A 5 m/s steady wind from the north: the plant starts trimmed in it (held at its trim servos it
// does not move), the trace shows the wind in NED, and the closed-loop hover holds. The loop does
// drift by some decimetres at first: the FDD's EKF runs the nominal (windless) model, whose
// estimate is biased in the wind (its WSSR jumps, a false alarm at once: the FDD issue's baseline).
TEST_F(WorldFlightTest, SteadyWindFlightStartsTrimmedAndHolds) {
  FlightSpec s = FaultFreeHover();
  s.world.wind_speed_m_s = 5.0;
  s.world.wind_from_deg = 0.0;
  const model::HeliParameters plant_params = PlantParameters(context().params, s.world);
  const model::TrimResult trim = model::Trim(plant_params, 0.0);
  ASSERT_TRUE(trim.converged);
  model::Plant plant(plant_params, trim.state, trim.servos);
  for (int k = 0; k < 50; ++k) plant.Step(trim.servos);
  EXPECT_LT((plant.state() - trim.state).cwiseAbs().maxCoeff(), 1e-8) << "open loop at the world trim: no drift in 1 s";
  const FlightResult r = Fly(context(), s, Arm::kShc);
  EXPECT_EQ(r.record.outcome, FlightOutcome::kReachedGoal) << r.record.message;
  ASSERT_GT(r.trace.size(), 100u);
  EXPECT_NEAR(r.trace[10].wind_ned(0), -5.0, 1e-12);
  EXPECT_EQ(r.trace[10].turbulence, Vector3d::Zero());
  EXPECT_LT(r.trace[0].attitude(1), context().trim.pitch_rad) << "nose down into the wind at t = 0";
  double first_second = 0.0;
  for (const TraceRow& row : r.trace) {
    if (row.t <= 1.0) first_second = std::max(first_second, row.position.norm());
  }
  EXPECT_LT(first_second, 0.5);
  EXPECT_LT(r.record.max_tracking_error_m, 1.0);
}

// Turbulence comes from its own stream: an all but zero intensity flies the same noise (positions
// equal to a few nanometres), whereas another sensor seed moves them by the noise level.
TEST_F(WorldFlightTest, TurbulenceDoesNotChangeTheSensorNoiseDraws) {
  FlightSpec calm = FaultFreeHover(4.0);
  calm.world.wind_speed_m_s = 3.0;
  calm.world.dryden = true;  // w20 = 0: the filter is off, the world path the same
  FlightSpec faint = calm;
  faint.world.w20_m_s = 1e-9;
  FlightSpec other_seed = calm;
  other_seed.seed = 77;
  const FlightResult a = Fly(context(), calm, Arm::kShc), b = Fly(context(), faint, Arm::kShc),
                     c = Fly(context(), other_seed, Arm::kShc);
  ASSERT_EQ(a.trace.size(), b.trace.size());
  double faint_gap = 0.0, seed_gap = 0.0, gust = 0.0;
  for (std::size_t i = 0; i < a.trace.size(); ++i) {
    faint_gap = std::max(faint_gap, (a.trace[i].position - b.trace[i].position).norm());
    seed_gap = std::max(seed_gap, (a.trace[i].position - c.trace[i].position).norm());
    gust = std::max(gust, b.trace[i].turbulence.norm());
  }
  EXPECT_GT(gust, 0.0);
  EXPECT_LT(faint_gap, 1e-6);
  EXPECT_GT(seed_gap, 1e-4);
}

TEST_F(WorldFlightTest, ModerateTurbulenceIsSeenInTheTraceAndIsDeterministic) {
  FlightSpec s = FaultFreeHover(10.0);
  s.world.wind_speed_m_s = 4.0;
  s.world.wind_from_deg = 270.0;  // from the west: blows east
  s.world.dryden = true;
  s.world.w20_m_s = 15.4;
  const FlightResult a = Fly(context(), s, Arm::kShc), b = Fly(context(), s, Arm::kShc);
  ASSERT_EQ(a.trace.size(), b.trace.size());
  double sum_east = 0.0, sum_sq_w = 0.0;
  for (std::size_t i = 0; i < a.trace.size(); ++i) {
    EXPECT_EQ(a.trace[i].wind_ned, b.trace[i].wind_ned);
    EXPECT_EQ(a.trace[i].position, b.trace[i].position);
    sum_east += a.trace[i].wind_ned(1);
    sum_sq_w += a.trace[i].turbulence(2) * a.trace[i].turbulence(2);
  }
  const double n = static_cast<double>(a.trace.size());
  // The mean east wind is 4 m/s plus the u gust (σ_u ≈ 2.9 m/s, correlation time 17 s ≫ 10 s:
  // one realisation, so only its sign and order are checked); σ_w = 1.54 m/s at 10 m.
  EXPECT_GT(sum_east / n, -4.0);
  EXPECT_LT(sum_east / n, 14.0);
  EXPECT_GT(std::sqrt(sum_sq_w / n), 0.3);
  EXPECT_LT(std::sqrt(sum_sq_w / n), 5.0);
}

TEST_F(WorldFlightTest, NoTrimInTheWorldIsAnOutcomeNotACrash) {
  FlightSpec s = FaultFreeHover();
  s.world.plant = {{"body.mass_kg", 40.0}};  // needs CT ≈ 0.010 > CTmax = 0.0055
  const FlightResult r = Fly(context(), s, Arm::kShc);
  EXPECT_EQ(r.record.outcome, FlightOutcome::kError);
  EXPECT_NE(r.record.message.find("no hover trim"), std::string::npos) << r.record.message;
}

TEST_F(WorldFlightTest, SensorBiasShiftsWhatTheFddSeesNotThePlant) {
  FlightSpec s = FaultFreeHover(20.0);
  s.world.sensor_bias[static_cast<int>(SensorGroup::kPosition)] = Vector3d(0.5, 0.0, 0.0);
  const FlightResult r = Fly(context(), s, Arm::kShc);
  // The loop holds the *measured* position at the reference: the true position settles 0.5 m south.
  EXPECT_NEAR(r.trace.back().position(0), -0.5, 0.1);
  EXPECT_NEAR(r.trace.back().position(1), 0.0, 0.1);
}

}  // namespace
}  // namespace shc
