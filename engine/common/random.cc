#include "engine/common/random.h"

#include <cmath>
#include <numbers>

namespace shc {

RandomStream::RandomStream(std::uint64_t seed, std::uint64_t index, std::uint64_t stream) {
  // Philox4x32 has a 64-bit key: mix seed and stream there; the flight index and the draw counter
  // go into the 128-bit counter, so distinct (seed, index, stream) never share a block.
  const std::uint64_t k = seed ^ (stream * 0x9E3779B97F4A7C15ULL);
  key_[0] = static_cast<std::uint32_t>(k);
  key_[1] = static_cast<std::uint32_t>(k >> 32);
  index_lo_ = static_cast<std::uint32_t>(index);
  index_hi_ = static_cast<std::uint32_t>(index >> 32);
}

void RandomStream::Refill() {
  Philox::ctr_type ctr;
  ctr[0] = static_cast<std::uint32_t>(counter_);
  ctr[1] = static_cast<std::uint32_t>(counter_ >> 32);
  ctr[2] = index_lo_;
  ctr[3] = index_hi_;
  const Philox::ctr_type out = Philox()(ctr, key_);
  words_[0] = out[0];
  words_[1] = out[1];
  words_[2] = out[2];
  words_[3] = out[3];
  ++counter_;
  next_word_ = 0;
}

std::uint64_t RandomStream::Bits() {
  if (next_word_ > 2) Refill();
  const std::uint64_t lo = words_[next_word_];
  const std::uint64_t hi = words_[next_word_ + 1];
  next_word_ += 2;
  return lo | (hi << 32);
}

double RandomStream::Uniform() {
  // 53 random bits, shifted by half an ulp: the result lies in (0, 1).
  const std::uint64_t bits = Bits() >> 11;
  return (static_cast<double>(bits) + 0.5) * 0x1.0p-53;
}

double RandomStream::Normal() {
  if (has_spare_normal_) {
    has_spare_normal_ = false;
    return spare_normal_;
  }
  const double u1 = Uniform();
  const double u2 = Uniform();
  const double radius = std::sqrt(-2.0 * std::log(u1));
  const double angle = 2.0 * std::numbers::pi * u2;
  spare_normal_ = radius * std::sin(angle);
  has_spare_normal_ = true;
  return radius * std::cos(angle);
}

}  // namespace shc
