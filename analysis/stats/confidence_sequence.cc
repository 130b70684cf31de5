#include "analysis/stats/confidence_sequence.h"

#include <cmath>
#include <limits>

#include "engine/common/check.h"

namespace shc::stats {
namespace {

double LogBeta(double a, double b) { return std::lgamma(a) + std::lgamma(b) - std::lgamma(a + b); }

// −ln L(p) = −S ln p − F ln(1 − p), +∞ where the likelihood is zero.
double NegativeLogLikelihood(double s, double f, double p) {
  const double infinity = std::numeric_limits<double>::infinity();
  if ((p == 0.0 && s > 0.0) || (p == 1.0 && f > 0.0)) return infinity;
  return -((s > 0.0 ? s * std::log(p) : 0.0) + (f > 0.0 ? f * std::log1p(-p) : 0.0));
}

// The root of ln M(p) = level between `inside` (ln M < level) and `outside` (ln M ≥ level);
// ln M(p) = mixture − ln L(p) with the p-free term `mixture` = ln B(a + S, b + F) − ln B(a, b).
double Bisect(double s, double f, double mixture, double level, double inside, double outside) {
  while (std::abs(outside - inside) > kSequenceTolerance) {
    const double middle = 0.5 * (inside + outside);
    if (mixture + NegativeLogLikelihood(s, f, middle) < level) {
      inside = middle;
    } else {
      outside = middle;
    }
  }
  return inside;
}

}  // namespace

double LogMixtureMartingale(const Proportion& proportion, double p, BetaPrior prior) {
  SHC_CHECK(p >= 0.0 && p <= 1.0) << "p must be in [0, 1], got " << p;
  SHC_CHECK(prior.a > 0.0 && prior.b > 0.0) << "the Beta prior needs a, b > 0";
  SHC_CHECK(proportion.k <= proportion.n) << "k > n";
  const double s = static_cast<double>(proportion.k);
  const double f = static_cast<double>(proportion.n - proportion.k);
  return LogBeta(prior.a + s, prior.b + f) - LogBeta(prior.a, prior.b) + NegativeLogLikelihood(s, f, p);
}

std::optional<Interval> BetaMixtureSequence(const Proportion& proportion, double confidence, BetaPrior prior) {
  SHC_CHECK(confidence > 0.0 && confidence < 1.0) << "confidence must be in (0, 1), got " << confidence;
  if (!proportion.measured()) return std::nullopt;
  const double level = -std::log1p(-confidence);  // ln(1/α)
  const double s = static_cast<double>(proportion.k);
  const double f = static_cast<double>(proportion.n - proportion.k);
  SHC_CHECK(prior.a > 0.0 && prior.b > 0.0) << "the Beta prior needs a, b > 0";
  const double mixture = LogBeta(prior.a + s, prior.b + f) - LogBeta(prior.a, prior.b);
  const double centre = s / (s + f);
  Interval out;
  out.lower = mixture + NegativeLogLikelihood(s, f, 0.0) < level ? 0.0 : Bisect(s, f, mixture, level, centre, 0.0);
  out.upper = mixture + NegativeLogLikelihood(s, f, 1.0) < level ? 1.0 : Bisect(s, f, mixture, level, centre, 1.0);
  return out;
}

}  // namespace shc::stats
