#pragma once
/// @file
/// Stable 64-bit FNV-1a content hashes (identical on every platform and run), printed as 16 hex
/// digits. Used for model, spec and weight identities; not a cryptographic hash.

#include <cstdint>
#include <string>
#include <string_view>

namespace shc {

class Fnv1a64 {
 public:
  void Update(std::string_view bytes) {
    for (char c : bytes) {
      state_ ^= static_cast<std::uint8_t>(c);
      state_ *= 1099511628211ULL;
    }
  }
  std::uint64_t digest() const { return state_; }

 private:
  std::uint64_t state_ = 1469598103934665603ULL;
};

/// 16 lowercase hex digits of a 64-bit value.
std::string Hex64(std::uint64_t v);
/// Hex64 of the FNV-1a hash of `bytes`.
std::string HexHash(std::string_view bytes);

}  // namespace shc
