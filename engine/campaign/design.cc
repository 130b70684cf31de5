#include "engine/campaign/design.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <string>

#include <boost/random/sobol.hpp>

#include "engine/common/check.h"
#include "engine/common/random.h"

namespace shc::campaign {
namespace {

constexpr double kSmallestCoordinate = 0x1.0p-54;
constexpr double kLargestCoordinate = 1.0 - 0x1.0p-53;  // the largest double below 1
constexpr std::uint64_t kMaxPermutedFlights = std::numeric_limits<std::uint32_t>::max();

double ToOpenUnit(double u) { return std::clamp(u, kSmallestCoordinate, kLargestCoordinate); }

// 64 random bits → (0, 1): the top 53 bits plus half an ulp, as RandomStream::Uniform().
double BitsToUnit(std::uint64_t bits) {
  return (static_cast<double>(bits >> 11) + 0.5) * 0x1.0p-53;
}

// Unbiased integer in [0, bound) by rejection (Lemire's threshold: 2⁶⁴ mod bound).
std::uint64_t UniformBelow(RandomStream& stream, std::uint64_t bound) {
  const std::uint64_t threshold = (0 - bound) % bound;
  while (true) {
    const std::uint64_t r = stream.Bits();
    if (r >= threshold) return r % bound;
  }
}

// Uniformly random permutation of {0, …, n − 1} (Fisher–Yates, Durstenfeld's form).
std::vector<std::uint32_t> RandomPermutation(RandomStream& stream, std::uint64_t n) {
  std::vector<std::uint32_t> permutation(n);
  std::iota(permutation.begin(), permutation.end(), 0u);
  for (std::uint64_t i = n; i > 1; --i) {
    const std::uint64_t j = UniformBelow(stream, i);
    std::swap(permutation[i - 1], permutation[j]);
  }
  return permutation;
}

}  // namespace

const char* ToString(DesignKind kind) {
  switch (kind) {
    case DesignKind::kMonteCarlo:
      return "mc";
    case DesignKind::kLatinHypercube:
      return "lhs";
    case DesignKind::kSobol:
      return "sobol";
  }
  return "unknown";
}

std::optional<DesignKind> ParseDesignKind(std::string_view name) {
  if (name == "mc") return DesignKind::kMonteCarlo;
  if (name == "lhs") return DesignKind::kLatinHypercube;
  if (name == "sobol") return DesignKind::kSobol;
  return std::nullopt;
}

std::vector<Diagnostic> ValidateDesign(DesignKind kind, std::uint64_t num_flights,
                                       DesignDims dims) {
  std::vector<Diagnostic> errors;
  auto fail = [&errors](const char* key, const std::string& rule) {
    errors.push_back(Diagnostic{"", 0, 0, key, rule});
  };
  if (num_flights == 0) fail("design.flights", "must be >= 1 (got 0)");
  const bool needs_permutation = kind == DesignKind::kLatinHypercube || dims.stratified > 0;
  if (needs_permutation && num_flights > kMaxPermutedFlights) {
    fail("design.flights", "must be < 2^32 for lhs or stratified factors (got " +
                               std::to_string(num_flights) + ")");
  }
  if (dims.continuous < 0) {
    fail("design.continuous", "must be >= 0 (got " + std::to_string(dims.continuous) + ")");
  }
  if (dims.stratified < 0) {
    fail("design.stratified", "must be >= 0 (got " + std::to_string(dims.stratified) + ")");
  }
  if (kind == DesignKind::kSobol && dims.continuous > kMaxSobolDimensions) {
    fail("design.continuous", "sobol supports at most " + std::to_string(kMaxSobolDimensions) +
                                  " dimensions (got " + std::to_string(dims.continuous) + ")");
  }
  return errors;
}

Design::Design(DesignKind kind, std::uint64_t seed, std::uint64_t num_flights, DesignDims dims)
    : kind_(kind), seed_(seed), num_flights_(num_flights), dims_(dims) {
  const std::vector<Diagnostic> errors = ValidateDesign(kind, num_flights, dims);
  SHC_CHECK(errors.empty()) << FormatDiagnostics(errors);
  if (kind_ == DesignKind::kLatinHypercube) {
    for (int d = 0; d < dims_.continuous; ++d) {
      RandomStream stream(seed_, static_cast<std::uint64_t>(d), StreamId("design.lhs"));
      lhs_permutation_.push_back(RandomPermutation(stream, num_flights_));
    }
  }
  if (kind_ == DesignKind::kSobol) {
    RandomStream stream(seed_, 0, StreamId("design.sobol.shift"));
    for (int d = 0; d < dims_.continuous; ++d) sobol_shift_.push_back(stream.Bits());
  }
  for (int f = 0; f < dims_.stratified; ++f) {
    RandomStream stream(seed_, static_cast<std::uint64_t>(f), StreamId("design.strata"));
    strata_offset_.push_back(stream.Uniform());
    strata_permutation_.push_back(RandomPermutation(stream, num_flights_));
  }
}

std::vector<double> Design::ContinuousFor(std::uint64_t flight_index) const {
  const auto dims = static_cast<std::size_t>(dims_.continuous);
  std::vector<double> u(dims);
  if (dims == 0) return u;
  switch (kind_) {
    case DesignKind::kMonteCarlo: {
      RandomStream stream(seed_, flight_index, StreamId("design"));
      for (double& x : u) x = stream.Uniform();
      break;
    }
    case DesignKind::kLatinHypercube: {
      RandomStream jitter(seed_, flight_index, StreamId("design.lhs.jitter"));
      const auto n = static_cast<double>(num_flights_);
      for (std::size_t d = 0; d < dims; ++d) {
        u[d] = ToOpenUnit((static_cast<double>(lhs_permutation_[d][flight_index]) +
                           jitter.Uniform()) / n);
      }
      break;
    }
    case DesignKind::kSobol: {
      // Point 0 is the origin; Boost's engine skips it, and seed(k − 1) puts it at point k.
      std::vector<std::uint64_t> x(dims, 0);
      if (flight_index > 0) {
        boost::random::sobol engine(dims);
        engine.seed(flight_index - 1);
        for (std::uint64_t& xi : x) xi = engine();
      }
      for (std::size_t d = 0; d < dims; ++d) {
        // Cranley–Patterson rotation on the 2⁻⁶⁴ grid: unsigned addition wraps modulo 1.
        u[d] = ToOpenUnit(BitsToUnit(x[d] + sobol_shift_[d]));
      }
      break;
    }
  }
  return u;
}

FlightPoint Design::PointFor(std::uint64_t flight_index) const {
  SHC_CHECK(flight_index < num_flights_)
      << "flight index " << flight_index << " outside [0, " << num_flights_ << ")";
  FlightPoint point;
  point.continuous = ContinuousFor(flight_index);
  point.stratified.resize(static_cast<std::size_t>(dims_.stratified));
  const auto n = static_cast<double>(num_flights_);
  for (std::size_t f = 0; f < point.stratified.size(); ++f) {
    point.stratified[f] = ToOpenUnit(
        (static_cast<double>(strata_permutation_[f][flight_index]) + strata_offset_[f]) / n);
  }
  return point;
}

FlightPoint PointFor(DesignKind kind, std::uint64_t seed, std::uint64_t flight_index,
                     std::uint64_t num_flights, DesignDims dims) {
  return Design(kind, seed, num_flights, dims).PointFor(flight_index);
}

}  // namespace shc::campaign
