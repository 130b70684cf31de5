// Sensor noise: statistics and determinism of the counter-based stream.

#include "engine/model/sensors.h"

#include <cmath>

#include <gtest/gtest.h>

#include "engine/model/trim.h"

namespace shc::model {
namespace {

TEST(SensorsTest, NoiseHasTheConfiguredStandardDeviations) {
  const HeliParameters p;
  const TrimResult t = Trim(p, 0.0);
  SensorModel sensors(p.sensors, RandomStream(7, 0, StreamId("sensors")));
  const Measurement exact = MeasureExact(t.state);
  constexpr int kSamples = 20000;
  Measurement sum = Measurement::Zero(), sum2 = Measurement::Zero();
  for (int k = 0; k < kSamples; ++k) {
    const Measurement e = sensors.Measure(t.state) - exact;
    sum += e;
    sum2 += e.cwiseProduct(e);
  }
  for (int i = 0; i < kNumMeasurements; ++i) {
    const double sigma = sensors.sigma()(i);
    // Mean within 5 standard errors; sample σ within 5 standard errors of σ/√(2N).
    EXPECT_NEAR(sum(i) / kSamples, 0.0, 5 * sigma / std::sqrt(kSamples)) << i;
    EXPECT_NEAR(std::sqrt(sum2(i) / kSamples), sigma, 5 * sigma / std::sqrt(2.0 * kSamples)) << i;
  }
}

TEST(SensorsTest, SameSeedSameNoiseOtherFlightOtherNoise) {
  const HeliParameters p;
  const TrimResult t = Trim(p, 0.0);
  SensorModel a(p.sensors, RandomStream(7, 3, StreamId("sensors")));
  SensorModel b(p.sensors, RandomStream(7, 3, StreamId("sensors")));
  SensorModel c(p.sensors, RandomStream(7, 4, StreamId("sensors")));
  for (int k = 0; k < 10; ++k) {
    const Measurement ya = a.Measure(t.state), yb = b.Measure(t.state), yc = c.Measure(t.state);
    EXPECT_EQ(ya, yb);
    EXPECT_NE(ya, yc);
  }
}

}  // namespace
}  // namespace shc::model
