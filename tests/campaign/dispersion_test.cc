#include "engine/campaign/dispersion.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <boost/math/distributions/normal.hpp>
#include <gtest/gtest.h>

#include "engine/common/random.h"

namespace shc::campaign {
namespace {

// Inverse CDFs evaluated at chosen u are exact up to Boost's quantile round-off.
constexpr double kQuantileRoundOff = 1e-12;
// A hand value quoted to 4 decimals (4.22555 rounds either way): one unit of the last digit.
constexpr double kFourDecimals = 1e-4;
// Statistical checks use 20 000 seed-fixed draws; 5 standard errors of the statistic is a bound a
// correct sampler meets for essentially every seed while a wrong formula misses by far more.
constexpr int kDraws = 20000;
constexpr double kStandardErrors = 5.0;

std::vector<double> Draws(const Dispersion& dispersion, std::uint64_t seed) {
  RandomStream stream(seed, 0, StreamId("dispersion_test"));
  std::vector<double> x(kDraws);
  for (double& xi : x) xi = SampleNumber(dispersion, stream.Uniform());
  return x;
}

double SampleMean(const std::vector<double>& x) {
  double sum = 0.0;
  for (const double xi : x) sum += xi;
  return sum / static_cast<double>(x.size());
}

double EmpiricalQuantile(std::vector<double> x, double q) {
  std::sort(x.begin(), x.end());
  return x[static_cast<std::size_t>(q * static_cast<double>(x.size() - 1))];
}

// Standard error of the q-quantile estimate for density f at the quantile: sqrt(q(1−q)/n)/f.
double QuantileStandardError(double q, double density) {
  return std::sqrt(q * (1.0 - q) / kDraws) / density;
}

TEST(Dispersion, InverseCdfAtChosenPoints) {
  const boost::math::normal_distribution<double> standard;
  EXPECT_EQ(SampleNumber(Constant{3.5}, 0.9), 3.5);
  EXPECT_NEAR(SampleNumber(Uniform{2.0, 40.0}, 0.25), 11.5, kQuantileRoundOff);
  EXPECT_NEAR(SampleNumber(Normal{1.0, 2.0}, boost::math::cdf(standard, 1.0)), 3.0, kQuantileRoundOff);
  EXPECT_NEAR(SampleNumber(Normal{1.0, 2.0}, 0.5), 1.0, kQuantileRoundOff);
  // Symmetric truncation: the median is the mean.
  EXPECT_NEAR(SampleNumber(TruncatedNormal{0.5, 0.2, 0.2, 0.8}, 0.5), 0.5, kQuantileRoundOff);
}

TEST(Dispersion, SampleMeanAndQuantilesMatch) {
  const struct {
    Dispersion dispersion;
    double sd;        // of one draw
    double q10, q90;  // true quantiles
    double density10, density90;
  } cases[] = {
      {Uniform{2.0, 40.0}, 38.0 / std::sqrt(12.0), 5.8, 36.2, 1.0 / 38.0, 1.0 / 38.0},
      {Normal{0.0, 0.05}, 0.05, -0.05 * 1.2815515655446004, 0.05 * 1.2815515655446004,
       boost::math::pdf(boost::math::normal_distribution<double>(0.0, 0.05), -0.0640776),
       boost::math::pdf(boost::math::normal_distribution<double>(0.0, 0.05), 0.0640776)},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(ToString(c.dispersion));
    const std::vector<double> x = Draws(c.dispersion, 1);
    EXPECT_NEAR(SampleMean(x), *Mean(c.dispersion), kStandardErrors * c.sd / std::sqrt(kDraws));
    EXPECT_NEAR(EmpiricalQuantile(x, 0.1), c.q10,
                kStandardErrors * QuantileStandardError(0.1, c.density10));
    EXPECT_NEAR(EmpiricalQuantile(x, 0.9), c.q90,
                kStandardErrors * QuantileStandardError(0.9, c.density90));
  }
}

TEST(TruncatedNormal, StaysInBoundsAndMatchesItsMean) {
  const TruncatedNormal cases[] = {
      {0.6, 0.3, 0.2, 1.0},  // λ-like: asymmetric truncation
      {0.0, 1.0, 4.0, 6.0},  // far upper tail (mass 3e-5): the survival-function branch
      {0.0, 1.0, -6.0, -4.0},
      {10.0, 2.0, -1e3, 1e3}};  // practically untruncated
  for (const TruncatedNormal& t : cases) {
    SCOPED_TRACE(ToString(t));
    EXPECT_TRUE(Validate(t, "x").empty());
    EXPECT_GE(t.Sample(1e-300), t.min);
    EXPECT_LE(t.Sample(1.0 - 1e-16), t.max);
    const std::vector<double> x = Draws(t, 2);
    for (const double xi : x) {
      ASSERT_GE(xi, t.min);
      ASSERT_LE(xi, t.max);
    }
    // The sd of a truncated normal is at most the parent sd and at most the interval width.
    const double sd_bound = std::min(t.sd, t.max - t.min);
    EXPECT_NEAR(SampleMean(x), t.Mean(), kStandardErrors * sd_bound / std::sqrt(kDraws));
  }
  // The untruncated case reproduces the parent normal.
  EXPECT_NEAR(TruncatedNormal({10.0, 2.0, -1e3, 1e3}).Mean(), 10.0, kQuantileRoundOff);
  // Far-tail mean E[X | 4 < X < 6] = (φ(4) − φ(6)) / (Q(4) − Q(6)) = 4.22555.
  EXPECT_NEAR(TruncatedNormal({0.0, 1.0, 4.0, 6.0}).Mean(), 4.2255, kFourDecimals);
}

TEST(Choice, InverseCdfWeightsAndMoments) {
  const Choice choice{{1.0, 2.0, 3.0, 4.0}, {0.5, 0.0, 0.25, 0.25}};
  EXPECT_EQ(choice.SampleIndex(0.1), 0u);
  EXPECT_EQ(choice.SampleIndex(0.5), 2u);  // the zero-weight value 1 is never chosen
  EXPECT_EQ(choice.SampleIndex(0.74), 2u);
  EXPECT_EQ(choice.SampleIndex(0.76), 3u);
  EXPECT_EQ(choice.SampleIndex(1.0 - 1e-16), 3u);
  EXPECT_NEAR(*choice.Mean(), 0.5 * 1 + 0.25 * 3 + 0.25 * 4, kQuantileRoundOff);
  EXPECT_EQ(std::get<double>(choice.Mode()), 1.0);
  const Choice names{{std::string("collective"), std::string("pedal")}, {}};
  EXPECT_NEAR(names.Probability(1), 0.5, kQuantileRoundOff);
  EXPECT_EQ(std::get<std::string>(Sample(names, 0.7)), "pedal");
  EXPECT_FALSE(Mean(names).has_value());
  EXPECT_EQ(std::get<std::string>(Nominal(names)), "collective");
  EXPECT_THROW(SampleNumber(names, 0.5), std::logic_error);
  EXPECT_EQ(CoordinateOf(names), Coordinate::kStratified);
  EXPECT_EQ(CoordinateOf(Constant{1.0}), Coordinate::kNone);
  EXPECT_EQ(CoordinateOf(Normal{}), Coordinate::kContinuous);
}

// Weights of 1e308 overflowed their sum (every draw went to one value); they are scaled by a power
// of two first, which is exact: the same draws as equal small weights, bit for bit.
TEST(Choice, HugeWeightsSplitLikeEqualOnes) {
  const Choice huge{{1.0, 2.0, 3.0, 4.0}, {1e308, 1e308, 1e308, 1e308}};
  const Choice ones{{1.0, 2.0, 3.0, 4.0}, {1.0, 1.0, 1.0, 1.0}};
  EXPECT_TRUE(Validate(huge, "c").empty());
  for (int k = 1; k < 1000; ++k) {
    const double u = k / 1000.0;
    EXPECT_EQ(huge.SampleIndex(u), ones.SampleIndex(u)) << u;
  }
  EXPECT_EQ(huge.Probability(2), 0.25);
  EXPECT_EQ(*huge.Mean(), 2.5);
  // Unequal large weights keep their ratios: 3e307 : 1e307.
  const Choice ratio{{0.0, 1.0}, {3e307, 1e307}};
  EXPECT_EQ(ratio.SampleIndex(0.74), 0u);
  EXPECT_EQ(ratio.SampleIndex(0.76), 1u);
}

TEST(Choice, SubnormalWeightsAreRefused) {
  const std::vector<Diagnostic> errors = Validate(Choice{{1.0, 2.0}, {5e-324, 1.0}}, "fault.actuator");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].key, "fault.actuator.weights");
  EXPECT_NE(errors[0].rule.find("subnormal"), std::string::npos) << errors[0].rule;
  EXPECT_TRUE(Validate(Choice{{1.0, 2.0}, {0.0, 2.2250738585072014e-308}}, "c").empty());
}

TEST(Dispersion, RejectsCoordinatesOutsideTheOpenUnitInterval) {
  EXPECT_THROW(SampleNumber(Uniform{0.0, 1.0}, 0.0), std::logic_error);
  EXPECT_THROW(SampleNumber(Normal{}, 1.0), std::logic_error);
}

bool HasKey(const std::vector<Diagnostic>& errors, const std::string& key) {
  return std::any_of(errors.begin(), errors.end(),
                     [&key](const Diagnostic& d) { return d.key == key; });
}

TEST(Dispersion, ValidationNamesEveryBrokenField) {
  EXPECT_TRUE(HasKey(Validate(Normal{0.0, 0.0}, "fault.bias"), "fault.bias.sd"));
  EXPECT_TRUE(HasKey(Validate(Normal{0.0, -1.0}, "fault.bias"), "fault.bias.sd"));
  EXPECT_TRUE(HasKey(Validate(Uniform{40.0, 2.0}, "fault.time"), "fault.time.min"));
  EXPECT_TRUE(HasKey(Validate(Uniform{1.0, 1.0}, "fault.time"), "fault.time.min"));
  EXPECT_TRUE(HasKey(Validate(Uniform{NAN, 1.0}, "fault.time"), "fault.time.min"));
  EXPECT_TRUE(HasKey(Validate(Constant{INFINITY}, "x"), "x.value"));
  // Negligible mass: [0.9, 1] is 40 sd above a mean of 0.5 with sd 0.01.
  const auto negligible = Validate(TruncatedNormal{0.5, 0.01, 0.9, 1.0}, "fault.lambda");
  ASSERT_EQ(negligible.size(), 1u);
  EXPECT_EQ(negligible[0].key, "fault.lambda");
  EXPECT_NE(negligible[0].rule.find("holds only"), std::string::npos);
  const auto two = Validate(TruncatedNormal{0.5, -1.0, 1.0, 0.0}, "fault.lambda");
  EXPECT_TRUE(HasKey(two, "fault.lambda.sd") && HasKey(two, "fault.lambda.min"));
  EXPECT_TRUE(HasKey(Validate(Choice{{}, {}}, "actuator"), "actuator.values"));
  EXPECT_TRUE(HasKey(Validate(Choice{{1.0, 2.0}, {1.0, -1.0}}, "a"), "a.weights"));
  EXPECT_TRUE(HasKey(Validate(Choice{{1.0, 2.0}, {0.0, 0.0}}, "a"), "a.weights"));
  EXPECT_TRUE(HasKey(Validate(Choice{{1.0, 2.0}, {1.0}}, "a"), "a.weights"));
  EXPECT_THROW(Choice({{1.0, 2.0}, {1.0}}).SampleIndex(0.5), std::logic_error);  // unvalidated
  EXPECT_TRUE(HasKey(Validate(Choice{{1.0, std::string("x")}, {}}, "a"), "a.values"));
  EXPECT_TRUE(Validate(Choice{{std::string("stuck")}, {}}, "kind").empty());
  EXPECT_TRUE(Validate(Uniform{0.2, 1.0}, "fault.lambda").empty());
}

TEST(Dispersion, ToStringRoundTripsNumbers) {
  EXPECT_EQ(ToString(TruncatedNormal{0.5, 0.2, 0.0, 1.0}),
            "truncated_normal(mean=0.5, sd=0.2, min=0, max=1)");
  EXPECT_EQ(ToString(Choice{{std::string("a"), std::string("b")}, {0.9, 0.1}}),
            "choice(values=[\"a\", \"b\"], weights=[0.9, 0.1])");
  EXPECT_EQ(ToString(Uniform{0.1, 1.0 / 3.0}), "uniform(min=0.1, max=0.3333333333333333)");
}

}  // namespace
}  // namespace shc::campaign
