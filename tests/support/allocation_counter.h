#pragma once
// Counts calls of the global operator new in this test binary (Drake's limit-malloc idea).
// Include in exactly one translation unit of a test executable.

#include <atomic>
#include <cstdlib>
#include <new>

namespace shc::test {
inline std::atomic<long> g_allocations{0};
inline std::atomic<bool> g_counting{false};

/// Allocations made while alive.
class AllocationCounter {
 public:
  AllocationCounter() : start_(g_allocations.load()) { g_counting = true; }
  ~AllocationCounter() { g_counting = false; }
  long count() const { return g_allocations.load() - start_; }

 private:
  long start_;
};
}  // namespace shc::test

void* operator new(std::size_t size) {
  if (shc::test::g_counting) ++shc::test::g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
