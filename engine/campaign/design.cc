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

// Kensler (2013), §3 `permute`: element i of the permutation of {0, …, n − 1} keyed by p. Every
// step is a bijection of the low bits under the mask w (odd multiplications, xor of constants,
// xor-shifts of the masked value), so the loop is a bijection of {0, …, w}; cycle walking (repeat
// while i >= n) restricts it to {0, …, n − 1} in fewer than two rounds on average (n > w / 2).
std::uint32_t HashedPermute(std::uint32_t i, std::uint32_t n, std::uint32_t p) {
  std::uint32_t w = n - 1;
  w |= w >> 1;
  w |= w >> 2;
  w |= w >> 4;
  w |= w >> 8;
  w |= w >> 16;
  do {
    i ^= p;
    i *= 0xe170893du;
    i ^= p >> 16;
    i ^= (i & w) >> 4;
    i ^= p >> 8;
    i *= 0x0929eb3fu;
    i ^= p >> 23;
    i ^= (i & w) >> 1;
    i *= 1u | p >> 27;
    i *= 0x6935fa69u;
    i ^= (i & w) >> 11;
    i *= 0x74dcb303u;
    i ^= (i & w) >> 2;
    i *= 0x9e501cc3u;
    i ^= (i & w) >> 2;
    i *= 0xc860a3dfu;
    i &= w;
    i ^= i >> 5;
  } while (i >= n);
  return static_cast<std::uint32_t>((std::uint64_t{i} + p) % n);
}

}  // namespace

std::uint64_t Design::Permutation::operator()(std::uint64_t i, std::uint64_t n) const {
  if (!table.empty()) return table[i];
  return HashedPermute(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(n), key);
}

const char* ToString(DesignKind kind) { return NameIn(kDesignKindNames, kind); }

std::optional<DesignKind> ParseDesignKind(std::string_view name) {
  return FromNameIn(kDesignKindNames, name);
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
  // The same stream gives the table (Fisher–Yates) or the key (hashed), never both.
  auto permutation = [this](RandomStream& stream) {
    Permutation p;
    if (num_flights_ <= kMaxShuffledFlights) {
      p.table = RandomPermutation(stream, num_flights_);
    } else {
      p.key = static_cast<std::uint32_t>(stream.Bits() >> 32);
    }
    return p;
  };
  if (kind_ == DesignKind::kLatinHypercube) {
    for (int d = 0; d < dims_.continuous; ++d) {
      RandomStream stream(seed_, static_cast<std::uint64_t>(d), StreamId("design.lhs"));
      lhs_permutation_.push_back(permutation(stream));
    }
  }
  if (kind_ == DesignKind::kSobol) {
    RandomStream stream(seed_, 0, StreamId("design.sobol.shift"));
    for (int d = 0; d < dims_.continuous; ++d) sobol_shift_.push_back(stream.Bits());
  }
  for (int f = 0; f < dims_.stratified; ++f) {
    RandomStream stream(seed_, static_cast<std::uint64_t>(f), StreamId("design.strata"));
    strata_offset_.push_back(stream.Uniform());
    strata_permutation_.push_back(permutation(stream));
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
        u[d] = ToOpenUnit((static_cast<double>(lhs_permutation_[d](flight_index, num_flights_)) +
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
        (static_cast<double>(strata_permutation_[f](flight_index, num_flights_)) + strata_offset_[f]) / n);
  }
  return point;
}

FlightPoint PointFor(DesignKind kind, std::uint64_t seed, std::uint64_t flight_index,
                     std::uint64_t num_flights, DesignDims dims) {
  return Design(kind, seed, num_flights, dims).PointFor(flight_index);
}

}  // namespace shc::campaign
