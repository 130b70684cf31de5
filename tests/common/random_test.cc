#include "engine/common/random.h"

#include <cmath>
#include <cstdint>
#include <vector>

#include <boost/math/distributions/chi_squared.hpp>
#include <gtest/gtest.h>

namespace shc {
namespace {

// With a fixed seed the statistic is deterministic; the 99.9 % chi-square quantile is the bound a
// healthy generator fails once in a thousand seeds, so a failure here means a real defect.
constexpr double kChiSquareLevel = 0.999;
// Moments of 10⁵ standard normals: 5 standard errors (SE of the mean 0.0032, of the variance
// 0.0045) — a generous, seed-fixed bound that still catches a wrong transform.
constexpr double kMomentTolerance = 5.0 * std::sqrt(2.0 / 1e5);

TEST(RandomStream, UniformPassesChiSquare) {
  constexpr int kBins = 100;
  constexpr int kDraws = 100000;
  RandomStream stream(12345, 7, StreamId("chi_square"));
  std::vector<int> counts(kBins, 0);
  for (int i = 0; i < kDraws; ++i) {
    const double u = stream.Uniform();
    ASSERT_GT(u, 0.0);
    ASSERT_LT(u, 1.0);
    ++counts[static_cast<int>(u * kBins)];
  }
  const double expected = static_cast<double>(kDraws) / kBins;
  double chi_square = 0.0;
  for (const int c : counts) chi_square += (c - expected) * (c - expected) / expected;
  const double bound =
      boost::math::quantile(boost::math::chi_squared_distribution<double>(kBins - 1), kChiSquareLevel);
  EXPECT_LT(chi_square, bound);
}

TEST(RandomStream, NormalMoments) {
  RandomStream stream(99, 0, StreamId("normal"));
  constexpr int kDraws = 100000;
  double sum = 0.0;
  double sum_squares = 0.0;
  for (int i = 0; i < kDraws; ++i) {
    const double z = stream.Normal();
    sum += z;
    sum_squares += z * z;
  }
  EXPECT_NEAR(sum / kDraws, 0.0, kMomentTolerance);
  EXPECT_NEAR(sum_squares / kDraws, 1.0, kMomentTolerance);
}

TEST(RandomStream, SameKeySameBitsDifferentKeyDifferentBits) {
  RandomStream a(1, 17, StreamId("design"));
  RandomStream b(1, 17, StreamId("design"));
  RandomStream other_name(1, 17, StreamId("sensors"));
  RandomStream other_index(1, 18, StreamId("design"));
  RandomStream other_seed(2, 17, StreamId("design"));
  int equal_name = 0;
  int equal_index = 0;
  int equal_seed = 0;
  for (int i = 0; i < 64; ++i) {
    const std::uint64_t bits = a.Bits();
    ASSERT_EQ(bits, b.Bits());
    equal_name += bits == other_name.Bits() ? 1 : 0;
    equal_index += bits == other_index.Bits() ? 1 : 0;
    equal_seed += bits == other_seed.Bits() ? 1 : 0;
  }
  EXPECT_EQ(equal_name, 0);
  EXPECT_EQ(equal_index, 0);
  EXPECT_EQ(equal_seed, 0);
}

TEST(RandomStream, DrawsDoNotDependOnOtherStreams) {
  // Interleaving draws of another stream does not change this one (no shared state).
  RandomStream alone(5, 3, StreamId("fault"));
  RandomStream interleaved(5, 3, StreamId("fault"));
  RandomStream noise(5, 3, StreamId("sensors"));
  for (int i = 0; i < 100; ++i) {
    noise.Normal();
    EXPECT_EQ(alone.Uniform(), interleaved.Uniform());
  }
}

}  // namespace
}  // namespace shc
