#pragma once
/// @file
/// Curves for the report: the running estimate of a rate with its Wilson band versus N (to show
/// convergence, docs/metrics.md §2) and the ROC of a detection threshold from two samples of
/// scores (e.g. per-flight WSSR maxima before onset or in fault-free flights = negatives, after
/// onset = positives).
///
/// Thread-safety: every function is pure and reentrant.

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "analysis/stats/intervals.h"

namespace shc::stats {

/// One point of a convergence curve: the first n outcomes (in flight-index order).
struct ConvergencePoint {
  Proportion proportion;  ///< k of the first n outcomes.
  double p = 0.0;         ///< k / n.
  Interval wilson;        ///< Two-sided Wilson interval at the curve's confidence.
};

/// Running estimate of P(outcome) after each checkpoint.
/// @param outcomes   outcome of each flight, in flight-index order (the order is part of the
///                   result: fix it before the campaign, never sort by outcome).
/// @param checkpoints strictly increasing counts in [1, outcomes.size()].
/// @throws std::logic_error if the checkpoints are not strictly increasing or out of range.
std::vector<ConvergencePoint> ConvergenceCurve(const std::vector<bool>& outcomes,
                                               std::span<const std::uint64_t> checkpoints,
                                               double confidence = 0.95);

/// About `per_decade` logarithmically spaced checkpoints from `first` to `total` (always ending
/// at `total`), without duplicates. Empty when total = 0.
std::vector<std::uint64_t> LogSpacedCheckpoints(std::uint64_t total, int per_decade = 10,
                                                std::uint64_t first = 10);

/// One operating point: every flight whose score is ≥ `threshold` raises an alarm.
struct RocPoint {
  double threshold = 0.0;
  Proportion false_positive;  ///< Negatives with score ≥ threshold, of all negatives.
  Proportion true_positive;   ///< Positives with score ≥ threshold, of all positives.
};

/// The ROC over all distinct observed scores.
struct RocCurve {
  /// One point per distinct score, thresholds descending (so both rates ascend), ending at (1, 1).
  /// The origin (threshold above every score) is implicit.
  std::vector<RocPoint> points;
  /// Area under the curve by the trapezoid rule from the origin, which equals the Mann–Whitney
  /// statistic P(S₊ > S₋) + ½·P(S₊ = S₋). std::nullopt when either sample is empty.
  std::optional<double> auc;
};

/// ROC from negative and positive scores (any order). A sample may be empty; its rate is then
/// "not measured" (n = 0). @throws std::logic_error if a score is NaN.
RocCurve ComputeRoc(std::span<const double> negative_scores,
                    std::span<const double> positive_scores);

}  // namespace shc::stats
