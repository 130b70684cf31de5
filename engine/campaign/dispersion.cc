#include "engine/campaign/dispersion.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

#include <boost/math/distributions/normal.hpp>

#include "engine/common/check.h"

namespace shc::campaign {
namespace {

using StandardNormal = boost::math::normal_distribution<double>;

void CheckUnit(double u) {
  SHC_CHECK(u > 0.0 && u < 1.0) << "a design coordinate must lie in (0, 1), got " << u;
}

// Shortest text that reads back to the same double.
std::string FormatNumber(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

double Phi(double z) { return boost::math::cdf(StandardNormal(), z); }
double PhiComplement(double z) { return boost::math::cdf(boost::math::complement(StandardNormal(), z)); }
double PhiInverse(double p) { return boost::math::quantile(StandardNormal(), p); }
double PhiComplementInverse(double q) {
  return boost::math::quantile(boost::math::complement(StandardNormal(), q));
}
double StandardPdf(double z) { return boost::math::pdf(StandardNormal(), z); }

struct Validator {
  std::string_view key;
  std::vector<Diagnostic>* out;

  void Fail(std::string_view field, const std::string& rule) const {
    std::string full_key(key);
    if (!field.empty()) full_key += "." + std::string(field);
    out->push_back(Diagnostic{"", 0, 0, full_key, rule});
  }
  void Finite(std::string_view field, double value) const {
    if (!std::isfinite(value)) Fail(field, "must be finite (got " + FormatNumber(value) + ")");
  }
  void Positive(std::string_view field, double value) const {
    if (!(value > 0.0)) Fail(field, "must be > 0 (got " + FormatNumber(value) + ")");
  }
  void Ordered(double min, double max) const {
    if (std::isfinite(min) && std::isfinite(max) && !(min < max)) {
      Fail("min", "must be < max (got min " + FormatNumber(min) + ", max " + FormatNumber(max) +
                      ")");
    }
  }
};

// Weights are used scaled by 2^-e, e the binary exponent of the largest weight, so that the largest
// is in [1, 2) and their sum at most 2n: weights of 1e308 do not overflow their sum. Scaling by a
// power of two is exact, so for weights whose sum did not overflow every sum, product and
// comparison below gives the bits it gave unscaled (the same flights in the same strata).
int WeightExponent(const Choice& choice) {
  double largest = 0.0;
  for (double w : choice.weights) largest = std::max(largest, w);
  return largest > 0.0 && std::isfinite(largest) ? std::ilogb(largest) : 0;
}

double ScaledWeight(const Choice& choice, std::size_t i, int exponent) {
  return choice.weights.empty() ? 1.0 : std::ldexp(choice.weights[i], -exponent);
}

double TotalWeight(const Choice& choice, int exponent) {
  if (choice.weights.empty()) return static_cast<double>(choice.values.size());
  double total = 0.0;
  for (std::size_t i = 0; i < choice.weights.size(); ++i) total += ScaledWeight(choice, i, exponent);
  return total;
}

double TotalWeight(const Choice& choice) { return TotalWeight(choice, WeightExponent(choice)); }

double WeightOf(const Choice& choice, std::size_t i) {
  SHC_CHECK(choice.weights.empty() || choice.weights.size() == choice.values.size())
      << "choice has " << choice.weights.size() << " weights for " << choice.values.size()
      << " values (validate first)";
  return ScaledWeight(choice, i, WeightExponent(choice));
}

}  // namespace

double Constant::Sample(double u) const {
  CheckUnit(u);
  return value;
}

double Uniform::Sample(double u) const {
  CheckUnit(u);
  return min + u * (max - min);
}

double Normal::Sample(double u) const {
  CheckUnit(u);
  return mean + sd * PhiInverse(u);
}

double TruncatedNormal::Mass() const {
  const double alpha = (min - mean) / sd;
  const double beta = (max - mean) / sd;
  if (alpha >= 0.0) return PhiComplement(alpha) - PhiComplement(beta);
  return Phi(beta) - Phi(alpha);
}

double TruncatedNormal::Sample(double u) const {
  CheckUnit(u);
  const double alpha = (min - mean) / sd;
  const double beta = (max - mean) / sd;
  double z = 0.0;
  if (alpha >= 0.0) {
    // Upper tail: interpolate the survival function, which keeps its relative precision there.
    const double q_alpha = PhiComplement(alpha);
    const double q_beta = PhiComplement(beta);
    z = PhiComplementInverse(q_alpha - u * (q_alpha - q_beta));
  } else {
    const double p_alpha = Phi(alpha);
    const double p_beta = Phi(beta);
    z = PhiInverse(p_alpha + u * (p_beta - p_alpha));
  }
  // Round-off at the interval ends can step outside by an ulp: clamp.
  return std::clamp(mean + sd * z, min, max);
}

double TruncatedNormal::Mean() const {
  const double alpha = (min - mean) / sd;
  const double beta = (max - mean) / sd;
  return mean + sd * (StandardPdf(alpha) - StandardPdf(beta)) / Mass();
}

std::size_t Choice::SampleIndex(double u) const {
  CheckUnit(u);
  SHC_CHECK(!values.empty()) << "empty choice";
  SHC_CHECK(weights.empty() || weights.size() == values.size())
      << "choice has " << weights.size() << " weights for " << values.size() << " values (validate first)";
  const int exponent = WeightExponent(*this);
  const double target = u * TotalWeight(*this, exponent);
  double cumulative = 0.0;
  std::size_t last_positive = 0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double w = ScaledWeight(*this, i, exponent);
    if (w > 0.0) last_positive = i;
    cumulative += w;
    if (w > 0.0 && target < cumulative) return i;
  }
  return last_positive;  // u · W rounded up to W: the last value with positive weight
}

double Choice::Probability(std::size_t i) const {
  SHC_CHECK(i < values.size()) << "choice index " << i << " out of " << values.size();
  return WeightOf(*this, i) / TotalWeight(*this);
}

std::optional<double> Choice::Mean() const {
  double mean = 0.0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double* number = std::get_if<double>(&values[i]);
    if (number == nullptr) return std::nullopt;
    mean += Probability(i) * *number;
  }
  return mean;
}

const ChoiceValue& Choice::Mode() const {
  SHC_CHECK(!values.empty()) << "empty choice";
  std::size_t best = 0;
  for (std::size_t i = 1; i < values.size(); ++i) {
    if (WeightOf(*this, i) > WeightOf(*this, best)) best = i;
  }
  return values[best];
}

Coordinate CoordinateOf(const Dispersion& dispersion) {
  if (std::holds_alternative<Constant>(dispersion)) return Coordinate::kNone;
  if (std::holds_alternative<Choice>(dispersion)) return Coordinate::kStratified;
  return Coordinate::kContinuous;
}

ChoiceValue Sample(const Dispersion& dispersion, double u) {
  return std::visit([u](const auto& d) -> ChoiceValue { return d.Sample(u); }, dispersion);
}

double SampleNumber(const Dispersion& dispersion, double u) {
  const ChoiceValue value = Sample(dispersion, u);
  const double* number = std::get_if<double>(&value);
  SHC_CHECK(number != nullptr) << "dispersion " << ToString(dispersion) << " is not numeric";
  return *number;
}

std::optional<double> Mean(const Dispersion& dispersion) {
  return std::visit([](const auto& d) -> std::optional<double> { return d.Mean(); }, dispersion);
}

ChoiceValue Nominal(const Dispersion& dispersion) {
  if (const Choice* choice = std::get_if<Choice>(&dispersion)) return choice->Mode();
  return *Mean(dispersion);
}

std::vector<Diagnostic> Validate(const Dispersion& dispersion, std::string_view key) {
  std::vector<Diagnostic> errors;
  const Validator check{key, &errors};
  if (const auto* constant = std::get_if<Constant>(&dispersion)) {
    check.Finite("value", constant->value);
  } else if (const auto* uniform = std::get_if<Uniform>(&dispersion)) {
    check.Finite("min", uniform->min);
    check.Finite("max", uniform->max);
    check.Ordered(uniform->min, uniform->max);
  } else if (const auto* normal = std::get_if<Normal>(&dispersion)) {
    check.Finite("mean", normal->mean);
    check.Finite("sd", normal->sd);
    check.Positive("sd", normal->sd);
  } else if (const auto* truncated = std::get_if<TruncatedNormal>(&dispersion)) {
    const std::size_t before = errors.size();
    check.Finite("mean", truncated->mean);
    check.Finite("sd", truncated->sd);
    check.Positive("sd", truncated->sd);
    check.Finite("min", truncated->min);
    check.Finite("max", truncated->max);
    check.Ordered(truncated->min, truncated->max);
    if (errors.size() == before && truncated->Mass() < kMinTruncatedMass) {
      check.Fail("", "truncation interval [" + FormatNumber(truncated->min) + ", " +
                         FormatNumber(truncated->max) + "] holds only " +
                         FormatNumber(truncated->Mass()) + " of N(" +
                         FormatNumber(truncated->mean) + ", " + FormatNumber(truncated->sd) +
                         "²); must be >= " + FormatNumber(kMinTruncatedMass));
    }
  } else if (const auto* choice = std::get_if<Choice>(&dispersion)) {
    if (choice->values.empty()) check.Fail("values", "must not be empty");
    const bool any_number = std::any_of(choice->values.begin(), choice->values.end(),
                                        [](const ChoiceValue& v) { return v.index() == 0; });
    const bool any_name = std::any_of(choice->values.begin(), choice->values.end(),
                                      [](const ChoiceValue& v) { return v.index() == 1; });
    if (any_number && any_name) check.Fail("values", "must be all numbers or all strings");
    for (const ChoiceValue& v : choice->values) {
      if (const double* number = std::get_if<double>(&v)) check.Finite("values", *number);
    }
    if (!choice->weights.empty()) {
      if (choice->weights.size() != choice->values.size()) {
        check.Fail("weights", "must have one weight per value (got " +
                                  std::to_string(choice->weights.size()) + " weights for " +
                                  std::to_string(choice->values.size()) + " values)");
      }
      for (std::size_t i = 0; i < choice->weights.size(); ++i) {
        const double w = choice->weights[i];
        if (!std::isfinite(w) || w < 0.0) {
          check.Fail("weights", "weight " + std::to_string(i) + " must be finite and >= 0 (got " +
                                    FormatNumber(w) + ")");
        } else if (w > 0.0 && w < std::numeric_limits<double>::min()) {
          // A subnormal keeps only a few significant bits: its ratio to the others, hence the split,
          // is not the one written.
          check.Fail("weights", "weight " + std::to_string(i) + " must be 0 or >= " +
                                    FormatNumber(std::numeric_limits<double>::min()) +
                                    " (got the subnormal " + FormatNumber(w) + ", which has lost precision)");
        }
      }
      const double total = TotalWeight(*choice);
      if (std::isfinite(total) && !(total > 0.0)) check.Fail("weights", "must not sum to 0");
    }
  }
  return errors;
}

std::string ToString(const Dispersion& dispersion) {
  if (const auto* constant = std::get_if<Constant>(&dispersion)) {
    return "constant(" + FormatNumber(constant->value) + ")";
  }
  if (const auto* uniform = std::get_if<Uniform>(&dispersion)) {
    return "uniform(min=" + FormatNumber(uniform->min) + ", max=" + FormatNumber(uniform->max) + ")";
  }
  if (const auto* normal = std::get_if<Normal>(&dispersion)) {
    return "normal(mean=" + FormatNumber(normal->mean) + ", sd=" + FormatNumber(normal->sd) + ")";
  }
  if (const auto* t = std::get_if<TruncatedNormal>(&dispersion)) {
    return "truncated_normal(mean=" + FormatNumber(t->mean) + ", sd=" + FormatNumber(t->sd) +
           ", min=" + FormatNumber(t->min) + ", max=" + FormatNumber(t->max) + ")";
  }
  const Choice& choice = std::get<Choice>(dispersion);
  std::string out = "choice(values=[";
  for (std::size_t i = 0; i < choice.values.size(); ++i) {
    if (i > 0) out += ", ";
    if (const double* number = std::get_if<double>(&choice.values[i])) {
      out += FormatNumber(*number);
    } else {
      out += "\"" + std::get<std::string>(choice.values[i]) + "\"";
    }
  }
  out += "], weights=[";
  for (std::size_t i = 0; i < choice.weights.size(); ++i) {
    if (i > 0) out += ", ";
    out += FormatNumber(choice.weights[i]);
  }
  return out + "])";
}

}  // namespace shc::campaign
