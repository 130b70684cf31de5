#pragma once
/// @file
/// Rates from weighted flights (importance sampling, docs/adaptive.md §3): the self-normalised
/// estimate of P(event) from flights drawn from a proposal q with likelihood ratios
/// w_i = p(x_i)/q(x_i) against the nominal density p,
///   p̂ = Σ w_i y_i / Σ w_i,       y_i ∈ {0, 1},
/// its effective sample size (Kish) n_Kish = (Σ w_i)² / Σ w_i², and the delta-method variance
///   V̂ = Σ w_i² (y_i − p̂)² / (Σ w_i)²
/// (Owen, "Monte Carlo theory, methods and examples", 2013, §9.2, self-normalised importance
/// sampling). The interval is Wilson's score interval at p̂ with the effective number of trials
/// n* = p̂(1 − p̂)/V̂ (the variance-matched n; n_Kish when V̂ = 0, e.g. no event seen), the
/// construction of Korn & Graubard, "Confidence intervals for proportions with small expected
/// number of positive counts estimated from survey data", Survey Methodology 24 (1998) 193–201,
/// which keeps the interval inside [0, 1] and behaves for rare events where p̂ ± z·sqrt(V̂) does not.
///
/// Thread-safety: pure functions.

#include <optional>
#include <vector>

#include "analysis/stats/intervals.h"

namespace shc::stats {

/// One weighted observation: event y and likelihood ratio w ≥ 0.
struct WeightedOutcome {
  bool event = false;
  double weight = 1.0;
};

struct WeightedEstimate {
  std::size_t n = 0;            ///< observations
  double estimate = 0.0;        ///< p̂ (self-normalised)
  double variance = 0.0;        ///< V̂ (delta method)
  double kish_ess = 0.0;        ///< (Σw)²/Σw²
  double effective_trials = 0.0;///< n* used by the interval
  Interval interval;            ///< Wilson at (p̂, n*)
};

/// The weighted estimate of P(event); std::nullopt with no observation or Σ w = 0.
/// @throws std::logic_error for a negative or non-finite weight or confidence ∉ (0, 1).
std::optional<WeightedEstimate> SelfNormalisedEstimate(const std::vector<WeightedOutcome>& outcomes,
                                                       double confidence = 0.95);

}  // namespace shc::stats
