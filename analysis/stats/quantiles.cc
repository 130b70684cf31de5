#include "analysis/stats/quantiles.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <boost/math/distributions/binomial.hpp>

#include "engine/common/check.h"

namespace shc::stats {
namespace {

void CheckSorted(std::span<const double> sorted) {
  SHC_CHECK(std::is_sorted(sorted.begin(), sorted.end())) << "values must be sorted ascending";
}

void CheckUnitOpen(double value, const char* name) {
  SHC_CHECK(value > 0.0 && value < 1.0) << name << " must be in (0, 1), got " << value;
}

}  // namespace

std::optional<double> QuantileType7(std::span<const double> sorted, double q) {
  SHC_CHECK(q >= 0.0 && q <= 1.0) << "quantile level must be in [0, 1], got " << q;
  CheckSorted(sorted);
  if (sorted.empty()) return std::nullopt;
  const double h = static_cast<double>(sorted.size() - 1) * q;
  const double floor_h = std::floor(h);
  const auto j = static_cast<std::size_t>(floor_h);
  if (j + 1 >= sorted.size()) return sorted.back();
  return sorted[j] + (h - floor_h) * (sorted[j + 1] - sorted[j]);
}

double OrderStatistic(std::span<const double> sorted, std::uint64_t r) {
  SHC_CHECK(r >= 1 && r <= sorted.size())
      << "order statistic r = " << r << " outside [1, " << sorted.size() << "]";
  CheckSorted(sorted);
  return sorted[r - 1];
}

std::vector<double> SortedCopy(std::span<const double> values) {
  std::vector<double> sorted(values.begin(), values.end());
  SHC_CHECK(std::none_of(sorted.begin(), sorted.end(), [](double v) { return std::isnan(v); }))
      << "NaN in sample";
  std::sort(sorted.begin(), sorted.end());
  return sorted;
}

double WilksConfidence(std::uint64_t sample_size, double coverage, std::uint64_t excluded) {
  CheckUnitOpen(coverage, "coverage");
  if (sample_size < excluded || sample_size == 0) return 0.0;
  const boost::math::binomial_distribution<double> binomial(static_cast<double>(sample_size),
                                                            coverage);
  return boost::math::cdf(binomial, static_cast<double>(sample_size - excluded));
}

std::uint64_t WilksSampleSize(double coverage, double confidence, WilksBound kind,
                              std::uint64_t order) {
  CheckUnitOpen(coverage, "coverage");
  CheckUnitOpen(confidence, "confidence");
  SHC_CHECK(order >= 1) << "Wilks order must be >= 1";
  const std::uint64_t excluded = kind == WilksBound::kTwoSided ? 2 * order : order;
  // β(N, m) increases with N; start from the one-sided order-1 closed form
  // N ≥ ln(1 − β)/ln γ, a lower bound for every m, and walk up.
  auto sample_size = static_cast<std::uint64_t>(
      std::max(1.0, std::floor(std::log1p(-confidence) / std::log(coverage))));
  sample_size = std::max(sample_size, excluded);
  while (WilksConfidence(sample_size, coverage, excluded) < confidence) ++sample_size;
  return sample_size;
}

std::optional<std::uint64_t> WilksUpperOrder(std::uint64_t sample_size, double coverage,
                                             double confidence) {
  CheckUnitOpen(coverage, "coverage");
  CheckUnitOpen(confidence, "confidence");
  if (sample_size == 0 || WilksConfidence(sample_size, coverage, 1) < confidence) {
    return std::nullopt;
  }
  // Smallest r in [1, N] with P(Bin(N, γ) ≤ r − 1) ≥ β; the CDF is monotone in r, so bisect.
  const boost::math::binomial_distribution<double> binomial(static_cast<double>(sample_size),
                                                            coverage);
  std::uint64_t low = 1;             // candidate lower end
  std::uint64_t high = sample_size;  // known to satisfy the condition
  while (low < high) {
    const std::uint64_t mid = low + (high - low) / 2;
    if (boost::math::cdf(binomial, static_cast<double>(mid - 1)) >= confidence) {
      high = mid;
    } else {
      low = mid + 1;
    }
  }
  return high;
}

std::optional<ToleranceBound> WilksUpperBound(std::span<const double> sorted, double coverage,
                                              double confidence) {
  CheckSorted(sorted);
  const std::optional<std::uint64_t> order = WilksUpperOrder(sorted.size(), coverage, confidence);
  if (!order) return std::nullopt;
  const double achieved = WilksConfidence(sorted.size(), coverage, sorted.size() - *order + 1);
  return ToleranceBound{sorted[*order - 1], *order, achieved};
}

std::optional<DistributionSummary> Summarize(std::span<const double> values) {
  if (values.empty()) return std::nullopt;
  const std::vector<double> sorted = SortedCopy(values);
  DistributionSummary summary;
  summary.n = sorted.size();
  summary.min = sorted.front();
  summary.max = sorted.back();
  summary.median = *QuantileType7(sorted, 0.5);
  summary.p95 = *QuantileType7(sorted, 0.95);
  summary.mean = std::accumulate(sorted.begin(), sorted.end(), 0.0) /
                 static_cast<double>(sorted.size());
  summary.upper_95_95 = WilksUpperBound(sorted, 0.95, 0.95);
  return summary;
}

}  // namespace shc::stats
