// No heap allocation per FDD step after construction (EKF with autodiff Jacobians, detector,
// isolation bank, AHC window), counted around N steps of a faulty flight.

#include <gtest/gtest.h>

#include "engine/common/random.h"
#include "engine/fdd/diagnoser.h"
#include "engine/model/plant.h"
#include "engine/model/sensors.h"
#include "tests/fdd/fdd_test_support.h"
#include "tests/support/allocation_counter.h"

namespace shc::fdd {
namespace {

TEST(FddNoAllocationTest, DiagnoserStepsDoNotAllocate) {
  const FddFlightSetup& setup = test::DefaultSetup();
  model::Plant plant(setup.params, setup.trim.state, setup.trim.servos);
  plant.SetFault({.actuator = 0, .kind = model::FaultKind::kAbrupt, .onset_s = 1.0, .effectiveness = 0.6});
  model::SensorModel sensors(setup.params.sensors, RandomStream(1, 0, StreamId("sensors")));
  FaultDiagnoser fdd(setup.model, LnnWeights{}, DefaultDiagnoserOptions(setup.params));
  fdd.Reset(setup.model.trim_state());
  int isolated_steps = 0;
  {
    shc::test::AllocationCounter counter;
    for (int k = 0; k < 200; ++k) {  // 4 s: detection, isolation and identification all run
      const Input v = setup.model.trim_input() + setup.gain * (fdd.ekf().state() - setup.model.trim_state());
      plant.Step(v);
      const DiagnoserStep step = fdd.Step(plant.time(), v, sensors.Measure(plant.state()));
      if (step.isolation.isolated >= 0) ++isolated_steps;
    }
    EXPECT_EQ(counter.count(), 0);
  }
  EXPECT_TRUE(fdd.detector().detected());
  EXPECT_GT(isolated_steps, 0);  // the counted region really exercised the whole pipeline
}

}  // namespace
}  // namespace shc::fdd
