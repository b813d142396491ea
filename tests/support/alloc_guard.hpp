#pragma once
// Allocation guard for tests: counts every heap allocation made while armed (malloc, calloc, realloc,
// the aligned allocators and every form of operator new / new[]), and forbids Eigen heap use
// (EIGEN_RUNTIME_NO_MALLOC). Link gk_test_support into the executable.
//
//   gk::test::AllocGuard guard;        // arms
//   run_ticks(10'000);
//   EXPECT_EQ(guard.allocations(), 0u);
//
// How allocations are seen:
// - Plain builds interpose malloc, calloc, realloc, aligned_alloc, posix_memalign and memalign (they
//   forward to glibc's __libc_* entry points). operator new is not replaced: libstdc++'s new, new[],
//   nothrow and aligned forms all allocate through those functions, and its deletes free through glibc's
//   free, so every new/delete pair stays libstdc++'s own and nothing can mismatch.
// - ASan, TSan, MSan and HWASan builds replace nothing. The sanitizer owns malloc and operator new, and
//   replacing only some forms of new breaks its new/delete pairing (alloc-dealloc-mismatch). There the
//   guard counts through the sanitizer's allocator hook (__sanitizer_install_malloc_and_free_hooks),
//   which sees malloc and every form of new alike, and the sanitizer keeps checking new/delete pairs.
//   One gap: TSan's hook misses direct calls of the C aligned allocators (aligned_alloc, posix_memalign,
//   memalign); aligned operator new is still counted.
// malloc_is_counted() is false only when neither way is in place (the hook could not be installed);
// tests that assert zero allocations then know the count is meaningless.

#include <cstdint>

namespace gk::test {

// Allocations counted since the process started while any guard was armed.
std::uint64_t armed_allocations();
// True when every heap allocation is counted (see above).
bool malloc_is_counted();
// How allocations are counted: "malloc interposed" or "sanitizer allocator hook" (or "not counted").
const char* counting_method();

class AllocGuard {
 public:
  AllocGuard();
  ~AllocGuard();
  AllocGuard(const AllocGuard&) = delete;
  AllocGuard& operator=(const AllocGuard&) = delete;
  // Allocations made while this guard was armed.
  std::uint64_t allocations() const;
  void disarm();

 private:
  std::uint64_t start_;
  bool armed_ = true;
};

}  // namespace gk::test
