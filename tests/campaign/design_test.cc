#include "engine/campaign/design.h"

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "engine/campaign/dispersion.h"

namespace shc::campaign {
namespace {

// Squared L2-star discrepancy by Warnock's formula (Warnock 1972):
//   D² = 3⁻ᵈ − (2¹⁻ᵈ/N) Σᵢ Πₖ (1 − x²ᵢₖ) + (1/N²) Σᵢ Σⱼ Πₖ (1 − max(xᵢₖ, xⱼₖ)).
double SquaredL2StarDiscrepancy(const std::vector<std::vector<double>>& points) {
  const double n = static_cast<double>(points.size());
  const std::size_t d = points.front().size();
  double single = 0.0;
  double pairs = 0.0;
  for (const auto& x : points) {
    double product = 1.0;
    for (const double xk : x) product *= 1.0 - xk * xk;
    single += product;
    for (const auto& y : points) {
      double pair_product = 1.0;
      for (std::size_t k = 0; k < d; ++k) pair_product *= 1.0 - std::max(x[k], y[k]);
      pairs += pair_product;
    }
  }
  return std::pow(3.0, -static_cast<double>(d)) -
         std::pow(2.0, 1.0 - static_cast<double>(d)) / n * single + pairs / (n * n);
}

// For N i.i.d. uniform points, E[D²] = (2⁻ᵈ − 3⁻ᵈ)/N.
double RandomSquaredDiscrepancy(std::size_t n, std::size_t d) {
  return (std::pow(2.0, -static_cast<double>(d)) - std::pow(3.0, -static_cast<double>(d))) /
         static_cast<double>(n);
}

// A rotated Sobol net of 1024 points in 4-D: D² is O((log N)^d / N²) against O(1/N) for random
// points. Measured D²/E[D²_random] is 0.06–0.13 over seeds 1–11, while random and LHS sets of the
// same size stayed above 0.35 there: a quarter separates them and fails for any structural bug
// (wrong seek, missing rotation, reused coordinates).
constexpr double kSobolDiscrepancyRatio = 0.25;
// The formula check averages this many random sets; the ratio of one set has a coefficient of
// variation near 0.8, so the mean of 40 has a standard error near 0.13 and ±0.4 is 3 of them.
constexpr int kRandomSets = 40;
constexpr double kRandomMeanTolerance = 0.4;
// LHS removes the one-dimensional (main-effect) part of D² only: measured mean ratio ≈ 0.55, so
// 0.8 over 8 sets is met with room yet rejects a design no better than random (mean 1).
constexpr int kLhsSets = 8;
constexpr double kLhsDiscrepancyRatio = 0.8;
// Two consecutive Sobol points differ by exactly 1/2 per coordinate before and after the rotation;
// the (0, 1) mapping keeps 53 of the 64 bits.
constexpr double kSobolGrid = 0x1.0p-52;

std::vector<std::vector<double>> ContinuousPoints(const Design& design) {
  std::vector<std::vector<double>> points;
  for (std::uint64_t i = 0; i < design.num_flights(); ++i) {
    points.push_back(design.PointFor(i).continuous);
  }
  return points;
}

TEST(LatinHypercube, OneSampleInEachStratumOfEachMarginal) {
  for (const std::uint64_t n : {1ull, 7ull, 1000ull}) {
    const Design design(DesignKind::kLatinHypercube, 42, n, DesignDims{5, 0});
    const auto points = ContinuousPoints(design);
    for (int d = 0; d < 5; ++d) {
      std::vector<int> hits(n, 0);
      for (const auto& x : points) {
        ASSERT_GT(x[d], 0.0);
        ASSERT_LT(x[d], 1.0);
        ++hits[static_cast<std::size_t>(x[d] * static_cast<double>(n))];
      }
      for (std::uint64_t s = 0; s < n; ++s) EXPECT_EQ(hits[s], 1) << "n " << n << " d " << d;
    }
  }
}

// Beyond kMaxShuffledFlights the permutations are hashed (Kensler), not tabulated: LHS still puts
// one flight in each stratum of each marginal, and a Choice factor's grid slots are a bijection.
TEST(LatinHypercube, HashedPermutationsOfLargeCampaignsStillStratify) {
  const std::uint64_t n = kMaxShuffledFlights + 3;
  const Design design(DesignKind::kLatinHypercube, 42, n, DesignDims{2, 1});
  std::vector<std::vector<char>> hits(3, std::vector<char>(n, 0));
  for (std::uint64_t i = 0; i < n; ++i) {
    const FlightPoint p = design.PointFor(i);
    for (int d = 0; d < 2; ++d) ++hits[static_cast<std::size_t>(d)][static_cast<std::size_t>(p.continuous[d] * static_cast<double>(n))];
    ++hits[2][static_cast<std::size_t>(p.stratified[0] * static_cast<double>(n))];
  }
  for (std::size_t d = 0; d < 3; ++d) {
    std::uint64_t ones = 0;
    for (const char h : hits[d]) ones += h == 1 ? 1 : 0;
    EXPECT_EQ(ones, n) << "coordinate " << d;
  }
  // Not the identity, and different per coordinate.
  EXPECT_NE(static_cast<std::uint64_t>(design.PointFor(0).continuous[0] * static_cast<double>(n)),
            static_cast<std::uint64_t>(design.PointFor(0).continuous[1] * static_cast<double>(n)));
}

TEST(Design, TheLargestCampaignCostsNothingBeforeItsFlights) {
  // 2³¹ flights: no table is built, so any flight's point is at hand at once (ctest's time shows it).
  const std::uint64_t n = std::uint64_t{1} << 31;
  for (const DesignKind kind : {DesignKind::kLatinHypercube, DesignKind::kMonteCarlo, DesignKind::kSobol}) {
    const Design design(kind, 7, n, DesignDims{8, 3});
    for (const std::uint64_t i : {std::uint64_t{0}, n / 3, n - 1}) {
      const FlightPoint p = design.PointFor(i);
      for (const double u : p.continuous) EXPECT_TRUE(u > 0.0 && u < 1.0);
      for (const double u : p.stratified) EXPECT_TRUE(u > 0.0 && u < 1.0);
    }
  }
}

// Mean of D² / E[D²_random] over `sets` designs with seeds 1, 2, …
double MeanDiscrepancyRatio(DesignKind kind, std::uint64_t n, int dims, int sets) {
  double sum = 0.0;
  for (int seed = 1; seed <= sets; ++seed) {
    const Design design(kind, static_cast<std::uint64_t>(seed), n, DesignDims{dims, 0});
    sum += SquaredL2StarDiscrepancy(ContinuousPoints(design)) /
           RandomSquaredDiscrepancy(n, static_cast<std::size_t>(dims));
  }
  return sum / sets;
}

TEST(Discrepancy, WarnockFormulaMatchesTheRandomExpectation) {
  // Self-check of the oracle: Monte Carlo sets average E[D²] = (2⁻ᵈ − 3⁻ᵈ)/N.
  const double ratio = MeanDiscrepancyRatio(DesignKind::kMonteCarlo, 128, 4, kRandomSets);
  EXPECT_NEAR(ratio, 1.0, kRandomMeanTolerance) << "mean ratio " << ratio;
}

TEST(LatinHypercube, BeatsRandomDiscrepancyOnAverage) {
  const double ratio = MeanDiscrepancyRatio(DesignKind::kLatinHypercube, 256, 4, kLhsSets);
  EXPECT_LT(ratio, kLhsDiscrepancyRatio) << "mean ratio " << ratio;
}

TEST(Sobol, ShiftedPointsHaveLowDiscrepancy) {
  const Design design(DesignKind::kSobol, 2024, 1024, DesignDims{4, 0});
  const double ratio =
      SquaredL2StarDiscrepancy(ContinuousPoints(design)) / RandomSquaredDiscrepancy(1024, 4);
  EXPECT_LT(ratio, kSobolDiscrepancyRatio) << "ratio " << ratio;
}

TEST(Sobol, NetStratifiesEachMarginalAfterTheShift) {
  // The first 2^m points of each coordinate are {j / 2^m}; a rotation keeps one per interval.
  const Design design(DesignKind::kSobol, 3, 256, DesignDims{6, 0});
  const auto points = ContinuousPoints(design);
  for (int d = 0; d < 6; ++d) {
    std::vector<int> hits(256, 0);
    for (const auto& x : points) ++hits[static_cast<std::size_t>(x[d] * 256.0)];
    for (const int h : hits) EXPECT_EQ(h, 1) << "dimension " << d;
  }
  // Points 0 (the origin) and 1 ((1/2, …, 1/2)) differ by exactly 1/2 modulo 1.
  for (int d = 0; d < 6; ++d) {
    const double gap = std::fmod(points[1][d] - points[0][d] + 1.0, 1.0);
    EXPECT_NEAR(gap, 0.5, kSobolGrid);
  }
}

TEST(Design, SameSeedAndIndexGiveSameBits) {
  for (const DesignKind kind :
       {DesignKind::kMonteCarlo, DesignKind::kLatinHypercube, DesignKind::kSobol}) {
    const DesignDims dims{3, 2};
    const Design a(kind, 77, 100, dims);
    const Design b(kind, 77, 100, dims);
    const Design other_seed(kind, 78, 100, dims);
    for (const std::uint64_t i : {0ull, 1ull, 55ull, 99ull}) {
      const FlightPoint p = a.PointFor(i);
      const FlightPoint free_function = PointFor(kind, 77, i, 100, dims);
      EXPECT_EQ(p.continuous, b.PointFor(i).continuous);
      EXPECT_EQ(p.stratified, b.PointFor(i).stratified);
      EXPECT_EQ(p.continuous, free_function.continuous);
      EXPECT_EQ(p.stratified, free_function.stratified);
      EXPECT_NE(p.continuous, other_seed.PointFor(i).continuous) << ToString(kind);
    }
  }
}

TEST(Design, PointsDoNotDependOnThreadsOrOrder) {
  const Design design(DesignKind::kLatinHypercube, 5, 400, DesignDims{3, 2});
  std::vector<FlightPoint> forward(400);
  for (std::uint64_t i = 0; i < 400; ++i) forward[i] = design.PointFor(i);
  std::vector<FlightPoint> threaded(400);
  auto worker = [&](std::uint64_t start) {
    for (std::uint64_t i = 400 - 1 - start; i < 400; i -= 2) threaded[i] = design.PointFor(i);
  };
  std::thread t0(worker, 0);
  std::thread t1(worker, 1);
  t0.join();
  t1.join();
  for (std::uint64_t i = 0; i < 400; ++i) {
    EXPECT_EQ(forward[i].continuous, threaded[i].continuous);
    EXPECT_EQ(forward[i].stratified, threaded[i].stratified);
  }
}

TEST(Stratified, ChoiceCountsWithinOneOfExpected) {
  const Choice actuators{{std::string("collective"), std::string("longitudinal"),
                          std::string("lateral"), std::string("pedal")},
                         {0.4, 0.3, 0.2, 0.1}};
  const Choice fault_free{{0.0, 1.0}, {0.9, 0.1}};
  const Choice kinds{{std::string("abrupt"), std::string("incipient"), std::string("stuck")},
                     {0.37, 0.33, 0.30}};
  for (const DesignKind kind : {DesignKind::kMonteCarlo, DesignKind::kSobol}) {
    for (const std::uint64_t n : {1000ull, 997ull, 13ull}) {
      const Design design(kind, 9, n, DesignDims{2, 3});
      const Choice* factors[] = {&actuators, &fault_free, &kinds};
      for (int f = 0; f < 3; ++f) {
        std::vector<std::uint64_t> counts(factors[f]->values.size(), 0);
        for (std::uint64_t i = 0; i < n; ++i) {
          ++counts[factors[f]->SampleIndex(design.PointFor(i).stratified[f])];
        }
        for (std::size_t c = 0; c < counts.size(); ++c) {
          const double expected = static_cast<double>(n) * factors[f]->Probability(c);
          EXPECT_LE(std::abs(static_cast<double>(counts[c]) - expected), 1.0)
              << "factor " << f << " value " << c << " n " << n;
        }
      }
    }
  }
}

TEST(Stratified, FactorsAreNotAlignedWithEachOther) {
  // Two equal-weight 4-way factors over 1600 flights: each of the 16 cells expects 100. Aligned
  // factors (the same permutation) would put 400 on the diagonal; independent ones give a
  // hypergeometric spread with sd ≈ 8.7, so ±50 is a > 5-sigma, seed-fixed bound.
  constexpr double kCellTolerance = 50.0;
  const Choice four{{0.0, 1.0, 2.0, 3.0}, {}};
  const Design design(DesignKind::kMonteCarlo, 11, 1600, DesignDims{0, 2});
  std::vector<int> cells(16, 0);
  for (std::uint64_t i = 0; i < 1600; ++i) {
    const FlightPoint p = design.PointFor(i);
    ++cells[four.SampleIndex(p.stratified[0]) * 4 + four.SampleIndex(p.stratified[1])];
  }
  for (const int c : cells) EXPECT_NEAR(c, 100.0, kCellTolerance);
}

TEST(Design, ValidationNamesTheField) {
  EXPECT_FALSE(ValidateDesign(DesignKind::kMonteCarlo, 0, DesignDims{1, 0}).empty());
  const auto too_many = ValidateDesign(DesignKind::kSobol, 10, DesignDims{4000, 0});
  ASSERT_EQ(too_many.size(), 1u);
  EXPECT_EQ(too_many[0].key, "design.continuous");
  EXPECT_TRUE(ValidateDesign(DesignKind::kLatinHypercube, 10, DesignDims{3, 1}).empty());
  EXPECT_THROW(Design(DesignKind::kMonteCarlo, 1, 0, DesignDims{1, 0}), std::logic_error);
  const Design design(DesignKind::kMonteCarlo, 1, 5, DesignDims{1, 0});
  EXPECT_THROW(design.PointFor(5), std::logic_error);
  EXPECT_EQ(ParseDesignKind("lhs"), DesignKind::kLatinHypercube);
  EXPECT_FALSE(ParseDesignKind("halton").has_value());
  EXPECT_STREQ(ToString(DesignKind::kSobol), "sobol");
}

}  // namespace
}  // namespace shc::campaign
