#pragma once
/// @file
/// Sample quantiles, order statistics and Wilks (distribution-free) tolerance bounds.
///
/// Wilks (1941): for N i.i.d. samples of a continuous variable X and the order statistics
/// X_(1) ≤ … ≤ X_(N), the number of samples below the γ-quantile x_γ is Binomial(N, γ), so
///   P(X_(r) ≥ x_γ) = P(Binomial(N, γ) ≤ r − 1).
/// Excluding m order statistics (the m − 1 largest for a one-sided upper bound X_(N−m+1), or r from
/// the bottom and s from the top with r + s = m for a two-sided interval [X_(r), X_(N−s+1)]), the
/// confidence that the bound covers at least a fraction γ is
///   β(N, m) = P(Binomial(N, γ) ≤ N − m).
/// For γ = β = 0.95: one-sided from the maximum (m = 1) needs N = 59, two-sided from the minimum and
/// maximum (m = 2) needs N = 93.
///
/// Thread-safety: every function is pure and reentrant.

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace shc::stats {

/// Hyndman & Fan (1996) type-7 quantile (the default of R and NumPy) of ascending `sorted`:
///   h = (N − 1) q,  Q(q) = x_⌊h⌋ + (h − ⌊h⌋)(x_⌊h⌋+1 − x_⌊h⌋)  (0-based x).
/// @param sorted ascending, finite values. @param q in [0, 1].
/// @returns std::nullopt for an empty sample. @throws std::logic_error if q ∉ [0, 1] or `sorted`
/// is not ascending.
std::optional<double> QuantileType7(std::span<const double> sorted, double q);

/// The r-th smallest value X_(r), 1-based (r = 1 is the minimum, r = N the maximum).
/// @throws std::logic_error unless 1 ≤ r ≤ N and `sorted` is ascending.
double OrderStatistic(std::span<const double> sorted, std::uint64_t r);

/// Sorted copy of `values`. @throws std::logic_error if a value is NaN.
std::vector<double> SortedCopy(std::span<const double> values);

/// Which Wilks bound.
enum class WilksBound {
  kOneSidedUpper,  ///< X_(N−m+1) bounds the γ-quantile from above (m = order).
  kTwoSided,       ///< [X_(m), X_(N−m+1)] covers a fraction γ (m = order from each end).
};

/// Confidence β(N, m) = P(Binomial(N, γ) ≤ N − m) that excluding m order statistics still covers a
/// fraction `coverage` (γ); 0 when N < m. @throws std::logic_error if γ ∉ (0, 1).
double WilksConfidence(std::uint64_t sample_size, double coverage, std::uint64_t excluded);

/// Smallest N whose Wilks bound of the given kind reaches `confidence`: 59 for one-sided 95 %/95 %
/// with order 1 (sample maximum), 93 for two-sided (minimum and maximum); 93 / 153 for order 2.
/// @param order ≥ 1: which order statistic from each used end.
std::uint64_t WilksSampleSize(double coverage, double confidence,
                              WilksBound kind = WilksBound::kOneSidedUpper, std::uint64_t order = 1);

/// The lowest order statistic X_(r) that is an upper `coverage`/`confidence` tolerance bound for a
/// sample of size N: the smallest r with P(Binomial(N, γ) ≤ r − 1) ≥ β. Returns r (1-based), or
/// std::nullopt when even the maximum does not suffice (N < 59 for 95 %/95 %).
std::optional<std::uint64_t> WilksUpperOrder(std::uint64_t sample_size, double coverage = 0.95,
                                             double confidence = 0.95);

/// An upper tolerance bound taken from the sample.
struct ToleranceBound {
  double value = 0.0;          ///< X_(order).
  std::uint64_t order = 0;     ///< 1-based order statistic used.
  double confidence = 0.0;     ///< Achieved confidence P(Binomial(N, γ) ≤ order − 1) ≥ requested.
};

/// The Wilks upper tolerance bound of ascending `sorted`, or std::nullopt if N is too small.
std::optional<ToleranceBound> WilksUpperBound(std::span<const double> sorted,
                                              double coverage = 0.95, double confidence = 0.95);

/// Distribution summary for a delay or error column.
struct DistributionSummary {
  std::uint64_t n = 0;
  double min = 0.0;
  double median = 0.0;   ///< Type-7 quantile at 0.5.
  double p95 = 0.0;      ///< Type-7 quantile at 0.95.
  double max = 0.0;
  double mean = 0.0;
  /// 95 %/95 % one-sided Wilks upper bound of the 0.95-quantile, when N ≥ 59.
  std::optional<ToleranceBound> upper_95_95;
};

/// Summary of `values` (any order); std::nullopt for an empty sample ("not measured").
/// @throws std::logic_error if a value is NaN.
std::optional<DistributionSummary> Summarize(std::span<const double> values);

}  // namespace shc::stats
