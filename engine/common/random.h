#pragma once
/// @file
/// Counter-based random streams (Random123 Philox4x32-10). A stream is keyed by
/// (campaign seed, flight index, stream name); draw n of a stream is a pure function of that key
/// and n, so results never depend on thread count, shard split or completion order. There is no
/// global generator anywhere in shc.

#include <cstdint>
#include <string_view>

#include <Random123/philox.h>

namespace shc {

/// 64-bit FNV-1a of a stream name: a stable, platform-independent key component.
constexpr std::uint64_t StreamId(std::string_view name) {
  std::uint64_t h = 1469598103934665603ULL;
  for (char c : name) {
    h ^= static_cast<std::uint8_t>(c);
    h *= 1099511628211ULL;
  }
  return h;
}

/// A deterministic stream of uniform and normal variates.
///
/// Thread-safety: a stream is a small value type; copy it per thread. Each draw advances its own
/// counter only.
class RandomStream {
 public:
  /// @param seed   campaign (or flight) seed.
  /// @param index  flight index within the campaign.
  /// @param stream stream identifier, usually StreamId("sensors") etc.
  RandomStream(std::uint64_t seed, std::uint64_t index, std::uint64_t stream);

  /// Uniform on the open interval (0, 1): never exactly 0 or 1.
  double Uniform();
  /// Standard normal N(0, 1) by Box–Muller on two uniforms (both outputs are used).
  double Normal();
  /// Raw 64 bits.
  std::uint64_t Bits();

  /// Number of 128-bit blocks consumed so far (for diagnostics and tests).
  std::uint64_t counter() const { return counter_; }

 private:
  using Philox = r123::Philox4x32;
  void Refill();

  Philox::key_type key_{};
  std::uint64_t counter_ = 0;
  std::uint32_t index_lo_ = 0;
  std::uint32_t index_hi_ = 0;
  std::uint32_t words_[4] = {0, 0, 0, 0};
  int next_word_ = 4;  // words of words_ already used (4 = empty)
  bool has_spare_normal_ = false;
  double spare_normal_ = 0.0;
};

}  // namespace shc
