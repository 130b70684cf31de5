#include "engine/common/range.h"

#include <charconv>
#include <cmath>

namespace shc {

bool InRange(const Range& r, double v) {
  return std::isfinite(v) && (r.min_open ? v > r.min : v >= r.min) && v <= r.max;
}

std::string DescribeRange(const Range& r) {
  if (!r.has_min()) return r.has_max() ? "<= " + FormatNumber(r.max) : "finite";
  if (!r.has_max()) return (r.min_open ? "> " : ">= ") + FormatNumber(r.min);
  return std::string(r.min_open ? "in (" : "in [") + FormatNumber(r.min) + ", " + FormatNumber(r.max) + "]";
}

std::string FormatNumber(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

}  // namespace shc
