#pragma once
/// ThreadSanitizer annotations for synchronisation that happens inside an uninstrumented library.
///
/// ThreadSanitizer orders two memory accesses only through synchronisation it sees: atomics and
/// mutexes in instrumented code, and the libc calls it intercepts. Debian's oneTBB (libtbb.so) is
/// not built with -fsanitize=thread, so the happens-before edges that its scheduler guarantees are
/// invisible to it:
///   - everything the calling thread wrote before `parallel_for` happens before every body;
///   - every body happens before `parallel_for` returns;
///   - the sub-range a body receives was written by the thread that split it, before the body runs.
/// Without these edges every read of the campaign's inputs in a worker, and every read of the body's
/// own `blocked_range`, is reported as a race, and the real races of the body are lost among them.
///
/// `ParallelHandoff` restores exactly the first two edges and `ReadTbbOwned` exempts exactly the
/// third read, so that the bodies stay unordered with respect to each other: a race between two
/// flights is still reported. Outside a -fsanitize=thread build every function here is empty.
///
/// Reference: the ThreadSanitizer manual, "dynamic annotations" (clang.llvm.org/docs/ThreadSanitizer
/// and github.com/google/sanitizers/wiki/ThreadSanitizerCppManual).
#if defined(__SANITIZE_THREAD__)
#include <sanitizer/tsan_interface.h>
extern "C" void AnnotateIgnoreReadsBegin(const char* file, int line);
extern "C" void AnnotateIgnoreReadsEnd(const char* file, int line);
#endif

namespace shc::tsan {

/// The two synchronisation points of one parallel loop. `Start()` in the spawning thread before the
/// loop; a `Body` guard at the top of every body; `Finish()` in the spawning thread after the loop.
/// Bodies only acquire `start_` and only release `finish_`, so they gain no edge between them.
class ParallelHandoff {
 public:
  void Start() { Release(&start_); }
  void Finish() { Acquire(&finish_); }

  /// Acquires the loop's start on construction and releases into its finish on destruction (also
  /// on an early return from the body).
  class Body {
   public:
    explicit Body(ParallelHandoff& handoff) : handoff_(handoff) { Acquire(&handoff_.start_); }
    ~Body() { Release(&handoff_.finish_); }
    Body(const Body&) = delete;
    Body& operator=(const Body&) = delete;

   private:
    ParallelHandoff& handoff_;
  };

 private:
  static void Acquire([[maybe_unused]] void* address) {
#if defined(__SANITIZE_THREAD__)
    __tsan_acquire(address);
#endif
  }
  static void Release([[maybe_unused]] void* address) {
#if defined(__SANITIZE_THREAD__)
    __tsan_release(address);
#endif
  }

  char start_ = 0;
  char finish_ = 0;
};

/// Reads `value`, an object the TBB scheduler wrote in another thread (a body's sub-range), without
/// a race report: the write and its publication both happen inside libtbb.so.
template <typename T>
T ReadTbbOwned(const T& value) {
#if defined(__SANITIZE_THREAD__)
  AnnotateIgnoreReadsBegin(__FILE__, __LINE__);
  T copy = value;
  AnnotateIgnoreReadsEnd(__FILE__, __LINE__);
  return copy;
#else
  return value;
#endif
}

}  // namespace shc::tsan
