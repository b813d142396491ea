#pragma once
// Heap-allocation counter: counts every heap allocation made while an AllocGuard is armed (malloc, calloc,
// realloc, the aligned allocators and every form of operator new / new[]), and forbids Eigen heap use
// (EIGEN_RUNTIME_NO_MALLOC) while armed. Link gk_alloc_counter into the executable; linking it replaces the
// process's allocator entry points (plain builds), so only executables that count allocations link it.
//
//   gk::AllocGuard guard;              // arms
//   run_ticks(10'000);
//   if (guard.allocations() != 0) ...  // allocations made by any thread while armed
//
// How allocations are seen:
// - Plain builds interpose malloc, calloc, realloc, aligned_alloc, posix_memalign and memalign (they
//   forward to glibc's __libc_* entry points). operator new is not replaced: libstdc++'s new, new[],
//   nothrow and aligned forms all allocate through those functions, and its deletes free through glibc's
//   free, so every new/delete pair stays libstdc++'s own and nothing can mismatch.
// - ASan, TSan, MSan and HWASan builds replace nothing. The sanitizer owns malloc and operator new, and
//   replacing only some forms of new breaks its new/delete pairing (alloc-dealloc-mismatch). There the
//   counter works through the sanitizer's allocator hook (__sanitizer_install_malloc_and_free_hooks),
//   which sees malloc and every form of new alike, and the sanitizer keeps checking new/delete pairs.
//   One gap: TSan's hook misses direct calls of the C aligned allocators (aligned_alloc, posix_memalign,
//   memalign); aligned operator new is still counted.
// malloc_is_counted() is false only when neither way is in place (the hook could not be installed); a
// zero count is then meaningless.
//
// Thread safety: the count and the armed state are atomics; guards may be armed on any thread and nest
// (the count is process-wide: a guard sees allocations of every thread while it is armed). Arming and
// reading are lock-free and allocation-free, so they may be called from a real-time tick.

#include <cstdint>

namespace gk {

// Allocations counted since the process started while any guard was armed.
std::uint64_t armed_allocations();
// True when every heap allocation is counted (see above).
bool malloc_is_counted();
// How allocations are counted: "malloc interposed" or "sanitizer allocator hook" (or "not counted").
const char* counting_method();

// Arms the counter for its lifetime (or until disarm()). Not copyable.
class AllocGuard {
 public:
  AllocGuard();
  ~AllocGuard();
  AllocGuard(const AllocGuard&) = delete;
  AllocGuard& operator=(const AllocGuard&) = delete;
  // Allocations counted (any thread) since this guard was armed.
  std::uint64_t allocations() const;
  // Stops this guard's arming (the count it reports keeps growing while other guards are armed).
  void disarm();

 private:
  std::uint64_t start_;
  bool armed_ = true;
};

}  // namespace gk
