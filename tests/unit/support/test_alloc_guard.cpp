// The allocation guard (tests/support/alloc_guard.hpp): each allocation form is counted once armed, and
// each one is freed by its matching form (under ASan a mismatch aborts the test).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>
#include <string>
#include <thread>
#include <vector>

#include "tests/support/alloc_guard.hpp"

namespace gk::test {
namespace {

// Keeps the compiler from eliding an allocation whose result is otherwise unused.
template <typename T>
T* escape(T* p) {
  asm volatile("" : : "g"(p) : "memory");
  return p;
}

// TSan's hook does not see the C aligned allocators (aligned_alloc, posix_memalign); see alloc_guard.hpp.
#if defined(__SANITIZE_THREAD__)
constexpr bool kCAlignedCounted = false;
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
constexpr bool kCAlignedCounted = false;
#else
constexpr bool kCAlignedCounted = true;
#endif
#else
constexpr bool kCAlignedCounted = true;
#endif

struct alignas(64) Wide {
  double v[8];
};

// Runs `f` under a fresh guard and returns the allocations it made.
template <typename F>
std::uint64_t counted(F&& f) {
  AllocGuard guard;
  f();
  return guard.allocations();
}

TEST(AllocGuard, CountingIsOnInThisBuild) {
  EXPECT_TRUE(malloc_is_counted()) << counting_method();
  EXPECT_NE(std::string(counting_method()), "not counted");
}

TEST(AllocGuard, NothingCountedWhileDisarmed) {
  const std::uint64_t before = armed_allocations();
  delete escape(new int(1));
  std::free(escape(std::malloc(16)));
  EXPECT_EQ(armed_allocations(), before);
}

TEST(AllocGuard, PlainNewAndDelete) {
  EXPECT_GE(counted([] { delete escape(new int(7)); }), 1u);
  EXPECT_GE(counted([] { delete[] escape(new int[5]); }), 1u);
}

TEST(AllocGuard, NothrowNew) {
  EXPECT_GE(counted([] { delete escape(new (std::nothrow) int(3)); }), 1u);
  EXPECT_GE(counted([] { delete[] escape(new (std::nothrow) int[9]); }), 1u);
  // The raw operators with their matching deletes (std::stable_sort's temporary buffer uses these).
  EXPECT_GE(counted([] { ::operator delete(escape(::operator new(32, std::nothrow)), std::nothrow); }), 1u);
  EXPECT_GE(counted([] { ::operator delete[](escape(::operator new[](32, std::nothrow)), std::nothrow); }),
            1u);
  EXPECT_GE(counted([] { ::operator delete(escape(::operator new(32, std::nothrow))); }), 1u);
}

TEST(AllocGuard, AlignedNew) {
  EXPECT_GE(counted([] {
              Wide* w = escape(new Wide{});
              EXPECT_EQ(reinterpret_cast<std::uintptr_t>(w) % 64, 0u);
              delete w;
            }),
            1u);
  EXPECT_GE(counted([] { delete[] escape(new Wide[3]); }), 1u);
  EXPECT_GE(counted([] { delete escape(new (std::nothrow) Wide{}); }), 1u);
  const auto al = std::align_val_t{128};
  EXPECT_GE(counted([al] { ::operator delete(escape(::operator new(40, al)), al); }), 1u);
#ifdef __cpp_sized_deallocation
  EXPECT_GE(counted([al] { ::operator delete(escape(::operator new(40, al)), 40, al); }), 1u);
#endif
  EXPECT_GE(counted([al] { ::operator delete[](escape(::operator new[](40, al)), al); }), 1u);
#ifdef __cpp_sized_deallocation
  EXPECT_GE(counted([al] { ::operator delete[](escape(::operator new[](40, al)), 40, al); }), 1u);
#endif
  EXPECT_GE(
      counted([al] { ::operator delete(escape(::operator new(40, al, std::nothrow)), al, std::nothrow); }),
      1u);
  EXPECT_GE(counted([al] {
              ::operator delete[](escape(::operator new[](40, al, std::nothrow)), al, std::nothrow);
            }),
            1u);
}

// Sized deletes exist when the compiler enables them (GCC by default in C++14 and later; clang with
// -fsized-deallocation).
TEST(AllocGuard, SizedDelete) {
#ifdef __cpp_sized_deallocation
  EXPECT_GE(counted([] { ::operator delete(escape(::operator new(24)), 24); }), 1u);
  EXPECT_GE(counted([] { ::operator delete[](escape(::operator new[](24)), 24); }), 1u);
#else
  GTEST_SKIP() << "sized deallocation is off in this compiler";
#endif
}

TEST(AllocGuard, CAllocators) {
  EXPECT_GE(counted([] { std::free(escape(std::malloc(10))); }), 1u);
  EXPECT_GE(counted([] { std::free(escape(std::calloc(4, 8))); }), 1u);
  EXPECT_GE(counted([] { std::free(escape(std::realloc(escape(std::malloc(8)), 4096))); }), 2u);
  const std::uint64_t aligned = kCAlignedCounted ? 1u : 0u;
  EXPECT_GE(counted([] { std::free(escape(std::aligned_alloc(64, 128))); }), aligned);
  EXPECT_GE(counted([] {
              void* p = nullptr;
              EXPECT_EQ(posix_memalign(&p, 256, 100), 0);
              EXPECT_EQ(reinterpret_cast<std::uintptr_t>(p) % 256, 0u);
              std::free(escape(p));
            }),
            aligned);
}

TEST(AllocGuard, LibraryAllocations) {
  // std::stable_sort takes its buffer with nothrow new and frees it with plain delete.
  std::vector<int> v(1000);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<int>((i * 7919) % 1000);
  EXPECT_GE(counted([&v] { std::stable_sort(v.begin(), v.end()); }), 1u);
  EXPECT_TRUE(std::is_sorted(v.begin(), v.end()));
  EXPECT_GE(counted([] {
              auto p = std::make_shared<Wide>();
              escape(p.get());
            }),
            1u);
  EXPECT_GE(counted([] {
              std::string s(100, 'x');
              escape(s.data());
            }),
            1u);
}

TEST(AllocGuard, AllocationsOnOtherThreadsCountToo) {
  std::thread t;
  const std::uint64_t n = counted([&t] {
    t = std::thread([] { delete escape(new int(1)); });
    t.join();
  });
  EXPECT_GE(n, 2u);  // the thread's state and the int
}

TEST(AllocGuard, NestedGuardsAndDisarm) {
  AllocGuard outer;
  {
    AllocGuard inner;
    delete escape(new int(1));
    EXPECT_GE(inner.allocations(), 1u);
  }
  const std::uint64_t after_inner = outer.allocations();
  EXPECT_GE(after_inner, 1u);
  outer.disarm();
  delete escape(new int(2));
  EXPECT_EQ(outer.allocations(), after_inner);
}

}  // namespace
}  // namespace gk::test
