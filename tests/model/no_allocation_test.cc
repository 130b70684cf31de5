// No heap allocation per simulation step after initialisation.

#include <gtest/gtest.h>

#include "engine/common/random.h"
#include "engine/model/plant.h"
#include "engine/model/sensors.h"
#include "engine/model/trim.h"
#include "engine/model/turbulence.h"
#include "tests/support/allocation_counter.h"

namespace shc::model {
namespace {

TEST(NoAllocationTest, PlantAndSensorStepsDoNotAllocate) {
  HeliParameters p;
  p.actuators.servo_dynamics = true;  // exercise every code path of the servos too
  const TrimResult trim = Trim(p, 0.0);
  ASSERT_TRUE(trim.converged);
  Plant plant(p, trim.state, trim.servos);
  ActuatorFault fault;
  fault.actuator = 0;
  fault.kind = FaultKind::kAbrupt;
  fault.effectiveness = 0.6;
  fault.onset_s = 0.5;
  plant.SetFault(fault);
  SensorModel sensors(p.sensors, RandomStream(1, 2, StreamId("sensors")));
  plant.Step(trim.servos);  // first step outside the counted region
  Measurement sum = Measurement::Zero();
  {
    test::AllocationCounter counter;
    for (int k = 0; k < 200; ++k) {
      ServoVector command = trim.servos;
      command(k % 4) += 0.01;
      plant.Step(command);
      sum += sensors.Measure(plant.state());
    }
    EXPECT_EQ(counter.count(), 0);
  }
  EXPECT_TRUE(sum.allFinite());
  EXPECT_TRUE(plant.finite());
}

TEST(NoAllocationTest, TurbulenceAndWindStepsDoNotAllocate) {
  HeliParameters p;
  p.environment.wind_north_m_s = -5.0;
  const TrimResult trim = Trim(p, 0.0);
  ASSERT_TRUE(trim.converged);
  Plant plant(p, trim.state, trim.servos);
  DrydenTurbulence turbulence(LowAltitudeScales(15.4, 10.0), 5.0, p.integration.control_period_s);
  RandomStream stream(1, 2, StreamId("turbulence"));
  auto normals = [&stream] {
    TurbulenceNormals n;
    for (int i = 0; i < kTurbulenceNormals; ++i) n(i) = stream.Normal();
    return n;
  };
  turbulence.Start(normals());
  {
    test::AllocationCounter counter;
    for (int k = 0; k < 200; ++k) {
      plant.SetWind(Vector3d(-5.0, 0.0, 0.0) + turbulence.velocity());
      turbulence.Step(normals());
      plant.Step(trim.servos);
    }
    EXPECT_EQ(counter.count(), 0);
  }
  EXPECT_TRUE(plant.finite());
}

TEST(NoAllocationTest, CounterSeesAnAllocation) {
  // The counter itself works: a vector allocation is counted.
  test::AllocationCounter counter;
  auto* v = new std::vector<double>(100);
  EXPECT_GE(counter.count(), 1);
  delete v;
}

}  // namespace
}  // namespace shc::model
