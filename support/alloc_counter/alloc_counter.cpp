#include "support/alloc_counter/alloc_counter.hpp"

#include <Eigen/Core>
#include <atomic>
#include <cerrno>
#include <cstddef>

// A sanitizer that owns the allocator (see the header): count through its hook, replace nothing.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__) || defined(__SANITIZE_HWADDRESS__)
#define GK_SANITIZER_ALLOCATOR 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(memory_sanitizer) || __has_feature(hwaddress_sanitizer)
#define GK_SANITIZER_ALLOCATOR 1
#endif
#endif

namespace {
std::atomic<int> g_armed{0};
std::atomic<std::uint64_t> g_count{0};
inline void note() {
  if (g_armed.load(std::memory_order_relaxed) > 0) g_count.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

#ifdef GK_SANITIZER_ALLOCATOR
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*,
                                                                             std::size_t),
                                                         void (*free_hook)(const volatile void*));
namespace {
void on_malloc(const volatile void*, std::size_t) {
  note();
}
void on_free(const volatile void*) {}
bool install_hook() {
  static const bool installed = __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free) != 0;
  return installed;
}
[[maybe_unused]] const bool g_hook_at_startup = install_hook();
}  // namespace
#else
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void* malloc(std::size_t n) {
  note();
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  note();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  note();
  return __libc_realloc(p, n);
}
// The aligned allocators (libstdc++'s aligned operator new uses aligned_alloc). glibc's free releases all.
void* memalign(std::size_t alignment, std::size_t n) {
  note();
  return __libc_memalign(alignment, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  note();
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  if (alignment % sizeof(void*) != 0 || (alignment & (alignment - 1)) != 0) return EINVAL;
  note();
  void* p = __libc_memalign(alignment, n);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
}
#endif

namespace gk {

std::uint64_t armed_allocations() {
  return g_count.load();
}

bool malloc_is_counted() {
#ifdef GK_SANITIZER_ALLOCATOR
  return install_hook();
#else
  return true;
#endif
}

const char* counting_method() {
  if (!malloc_is_counted()) return "not counted";
#ifdef GK_SANITIZER_ALLOCATOR
  return "sanitizer allocator hook";
#else
  return "malloc interposed";
#endif
}

AllocGuard::AllocGuard() : start_(g_count.load()) {
  g_armed.fetch_add(1);
  Eigen::internal::set_is_malloc_allowed(false);
}

AllocGuard::~AllocGuard() {
  disarm();
}

void AllocGuard::disarm() {
  if (!armed_) return;
  armed_ = false;
  if (g_armed.fetch_sub(1) == 1) Eigen::internal::set_is_malloc_allowed(true);
}

std::uint64_t AllocGuard::allocations() const {
  return g_count.load() - start_;
}

}  // namespace gk
