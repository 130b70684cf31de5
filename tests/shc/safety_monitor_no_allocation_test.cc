// The safety monitor is fed every control period of every flight: its Step does not allocate.

#include <gtest/gtest.h>

#include "engine/shc/safety_monitor.h"
#include "tests/support/allocation_counter.h"

namespace shc {
namespace {

TEST(SafetyMonitorNoAllocationTest, StepDoesNotAllocate) {
  SafetyThresholds limits;
  SafetyMonitor m(limits, {Vector3d::Zero(), Vector3d(8.0, 8.0, 13.0), Vector3d(20.0, 20.0, 20.0)},
                  {SphereObstacle{Vector3d(10.0, 10.0, 10.0), 1.0}}, 1.0);
  SafetySample s;
  m.Step(s);  // first sample outside the counted region
  {
    test::AllocationCounter counter;
    for (int k = 1; k <= 500; ++k) {
      s.t_s = 0.02 * k;
      s.position = Vector3d(0.02 * k, 0.02 * k, 0.03 * k);
      s.reference = s.position + Vector3d(0.1, 0.0, 0.0);
      s.saturated = k % 7 == 0;
      s.euler = Vector3d(k % 3 == 0 ? 2.0 : 0.0, 0.0, 0.0);  // the attitude rule broken: a violation too
      m.Step(s);
    }
    EXPECT_EQ(counter.count(), 0);
  }
  EXPECT_FALSE(m.Verdict(FlightOutcome::kTimeout).survived);
}

}  // namespace
}  // namespace shc
