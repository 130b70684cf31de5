#pragma once
/// @file
/// Channel 1 of the three error channels (CONTRIBUTING.md, "Error channels"): programmer errors and broken
/// invariants. `SHC_CHECK(cond) << "context"` throws `std::logic_error` naming the condition, file
/// and line when `cond` is false. Always on. Never use it for user input (see result.h) or for
/// numerical outcomes (those are data in result structs).

#include <sstream>
#include <stdexcept>
#include <string>

namespace shc::internal {

/// Collects a message and throws on destruction of the temporary (end of the full expression).
class CheckFailure {
 public:
  CheckFailure(const char* condition, const char* file, int line) {
    stream_ << file << ":" << line << ": check failed: " << condition << " ";
  }
  CheckFailure(const CheckFailure&) = delete;
  CheckFailure& operator=(const CheckFailure&) = delete;
  [[noreturn]] ~CheckFailure() noexcept(false) { throw std::logic_error(stream_.str()); }
  template <class T>
  CheckFailure& operator<<(const T& value) {
    stream_ << value;
    return *this;
  }

 private:
  std::ostringstream stream_;
};

}  // namespace shc::internal

#define SHC_CHECK(condition) \
  if (condition) {           \
  } else                     \
    ::shc::internal::CheckFailure(#condition, __FILE__, __LINE__)
