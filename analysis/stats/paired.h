#pragma once
/// @file
/// Paired comparison of two arms flown with common random numbers: the exact McNemar test on the
/// discordant pairs and a confidence interval for the difference of the paired proportions.
///
/// Choice of interval: Newcombe's hybrid score ("square-and-add") interval for paired data,
/// method 10 of R. G. Newcombe, "Improved confidence intervals for the difference between binomial
/// proportions based on paired data", Statistics in Medicine 17 (1998) 2635–2650. It combines the
/// Wilson intervals [l₁, u₁], [l₂, u₂] of the two marginal proportions with a correlation
/// correction, never leaves [−1, 1], is defined for every table (including zero cells) and has
/// close-to-nominal coverage; the asymptotic Wald interval overshoots and the exact conditional
/// interval is effectively one-sided when there are few discordant pairs (Newcombe 1998). With
/// D = p̂₁ − p̂₂, and φ̂ the continuity-corrected correlation of the table,
///   L = D − sqrt((p̂₁ − l₁)² − 2φ̂(p̂₁ − l₁)(u₂ − p̂₂) + (u₂ − p̂₂)²),
///   U = D + sqrt((p̂₂ − l₂)² − 2φ̂(p̂₂ − l₂)(u₁ − p̂₁) + (u₁ − p̂₁)²),
///   A = both·neither − only_first·only_second,
///   φ̂ = (A − n/2)/sqrt(R₁R₂C₁C₂) if A > n/2, 0 if 0 ≤ A ≤ n/2, A/sqrt(R₁R₂C₁C₂) if A < 0
/// (R, C the margins; φ̂ = 0 when a margin is empty).
///
/// Thread-safety: every function is pure and reentrant.

#include <cstdint>
#include <optional>
#include <vector>

#include "analysis/stats/intervals.h"

namespace shc::stats {

/// 2 × 2 table of paired binary outcomes (e.g. "safe" in arm 1 and arm 2 of the same flight).
struct PairedTable {
  std::uint64_t both = 0;         ///< Success in both arms.
  std::uint64_t only_first = 0;   ///< Success in the first arm only (discordant, b).
  std::uint64_t only_second = 0;  ///< Success in the second arm only (discordant, c).
  std::uint64_t neither = 0;      ///< Failure in both arms.

  std::uint64_t n() const { return both + only_first + only_second + neither; }
  /// Success proportion of the first arm, (both + only_first) / n.
  Proportion first() const { return Proportion{both + only_first, n()}; }
  /// Success proportion of the second arm, (both + only_second) / n.
  Proportion second() const { return Proportion{both + only_second, n()}; }
};

/// Cross-tabulates two equally long outcome vectors (element i = flight i in each arm).
/// @throws std::logic_error if the sizes differ.
PairedTable TabulatePairs(const std::vector<bool>& first, const std::vector<bool>& second);

/// Exact McNemar test.
struct McNemarResult {
  std::uint64_t only_first = 0;   ///< b.
  std::uint64_t only_second = 0;  ///< c.
  /// Two-sided exact p-value: under H₀ (equal marginal success probabilities) b ~ Binomial(b + c,
  /// 1/2), p = min(1, 2·P(X ≤ min(b, c))). 1 when there are no discordant pairs.
  double p_value = 1.0;
};

/// The exact (binomial) McNemar test on the discordant pairs of `table`.
McNemarResult McNemarExact(const PairedTable& table);

/// Difference of paired proportions p̂₁ − p̂₂ with its interval.
struct PairedDifference {
  double estimate = 0.0;  ///< (only_first − only_second) / n.
  Interval interval;      ///< Newcombe method-10 interval, inside [−1, 1].
};

/// Newcombe's hybrid score interval (see the file comment) at `confidence`.
/// @returns std::nullopt when the table is empty (n = 0: not measured).
/// @throws std::logic_error if confidence ∉ (0, 1).
std::optional<PairedDifference> NewcombePairedDifference(const PairedTable& table,
                                                         double confidence = 0.95);

}  // namespace shc::stats
