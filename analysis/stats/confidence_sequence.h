#pragma once
/// @file
/// A time-uniform confidence sequence for a Bernoulli proportion: the conjugate (beta-binomial)
/// mixture martingale of Robbins (1970) and Lai (1976). Unlike a fixed-n interval (Wilson,
/// Clopper–Pearson), it stays valid at a data-dependent stopping time: with probability at least
/// 1 − α the true p lies in C_t for every t at once, so it holds at any stopping time τ.
///
/// Construction. After t Bernoulli(p) draws with S successes the likelihood is
/// L_t(q) = q^S (1 − q)^(t−S). Mixing the likelihood ratio over a Beta(a, b) prior π gives
///   M_t(p) = ∫ L_t(q) / L_t(p) dπ(q) = B(a + S, b + t − S) / (B(a, b) · p^S (1 − p)^(t−S)),
/// a nonnegative martingale with M_0 = 1 under p. Ville's inequality gives
/// P(∃t : M_t(p) ≥ 1/α) ≤ α, so
///   C_t = { p ∈ [0, 1] : ln M_t(p) < ln(1/α) }
/// is a (1 − α) confidence sequence. −ln L_t(p) is convex in p, so C_t is an interval around
/// p̂ = S/t (M_t(p̂) ≤ 1 < 1/α); its ends are found by bisection to kSequenceTolerance.
/// The prior is Jeffreys' Beta(1/2, 1/2). References: H. Robbins, "Statistical methods related to
/// the law of the iterated logarithm", Ann. Math. Statist. 41 (1970) 1397–1409; T. L. Lai, "On
/// confidence sequences", Ann. Statist. 4 (1976) 265–280; S. R. Howard, A. Ramdas, J. McAuliffe,
/// J. Sekhon, "Time-uniform, nonparametric, nonasymptotic confidence sequences", Ann. Statist. 49
/// (2021) 1055–1080 (§3, conjugate mixtures).
///
/// The width grows like sqrt(p(1 − p) ln(t)/t) rather than sqrt(p(1 − p)/t): the price of being
/// valid at every t. The sequence depends only on (S, t), so checking it at batch boundaries of a
/// campaign is cheap.
///
/// Thread-safety: pure functions.

#include <cstdint>
#include <optional>

#include "analysis/stats/intervals.h"

namespace shc::stats {

/// Bisection tolerance on the interval's ends (absolute, in probability units).
inline constexpr double kSequenceTolerance = 1e-10;

/// The mixing prior Beta(a, b) of the confidence sequence.
struct BetaPrior {
  double a = 0.5;
  double b = 0.5;
};

/// ln M_t(p) for S = proportion.k successes in t = proportion.n draws, p ∈ [0, 1]; +∞ where the
/// likelihood at p is zero (p = 0 with S > 0, p = 1 with S < t).
/// @throws std::logic_error if p ∉ [0, 1] or the prior is not positive.
double LogMixtureMartingale(const Proportion& proportion, double p, BetaPrior prior = {});

/// C_t at level `confidence` = 1 − α; std::nullopt when n = 0 ("not measured": C_0 = [0, 1]).
/// @throws std::logic_error if confidence ∉ (0, 1).
std::optional<Interval> BetaMixtureSequence(const Proportion& proportion, double confidence = 0.95,
                                            BetaPrior prior = {});

}  // namespace shc::stats
