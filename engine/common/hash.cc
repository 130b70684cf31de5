#include "engine/common/hash.h"

#include <cstdio>

namespace shc {

std::string Hex64(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::string HexHash(std::string_view bytes) {
  Fnv1a64 h;
  h.Update(bytes);
  return Hex64(h.digest());
}

}  // namespace shc
