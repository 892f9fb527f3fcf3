// Counts every heap allocation of a test process, for the tests that prove a per-step path
// allocates nothing. Include it from exactly one .cpp of a test executable: it defines malloc
// and friends (Eigen allocates with std::malloc; operator new goes through malloc). Under
// AddressSanitizer, which owns malloc, its allocation hook counts instead.
//
//   EXPECT_EQ(erts::testing::allocations_in([&] { net.forward_single(obs); }), 0);
#pragma once
#include <atomic>
#include <cstddef>
#include <functional>

namespace erts::testing {
inline std::atomic<long> g_heap_allocations{0};
inline void count_allocation() { g_heap_allocations.fetch_add(1, std::memory_order_relaxed); }
// Heap allocations since the process started.
inline long heap_allocations() { return g_heap_allocations.load(); }
// Heap allocations made while f runs.
inline long allocations_in(const std::function<void()>& f) {
  const long before = heap_allocations();
  f();
  return heap_allocations() - before;
}
}  // namespace erts::testing

#if defined(__SANITIZE_ADDRESS__)
// Declared here: GCC's libasan exports it, but Debian ships its header only with clang.
extern "C" int __sanitizer_install_malloc_and_free_hooks(
    void (*malloc_hook)(const volatile void*, std::size_t),
    void (*free_hook)(const volatile void*));
namespace erts::testing {
inline void on_malloc(const volatile void*, std::size_t) { count_allocation(); }
inline void on_free(const volatile void*) {}
inline const int g_malloc_hooks = __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free);
}  // namespace erts::testing
#else
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void* malloc(std::size_t n) {
  erts::testing::count_allocation();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t s) {
  erts::testing::count_allocation();
  return __libc_calloc(n, s);
}
void* realloc(void* p, std::size_t n) {
  erts::testing::count_allocation();
  return __libc_realloc(p, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) {
  erts::testing::count_allocation();
  return __libc_memalign(a, n);
}
int posix_memalign(void** p, std::size_t a, std::size_t n) {
  erts::testing::count_allocation();
  *p = __libc_memalign(a, n);
  return *p ? 0 : 12;  // ENOMEM
}
}
#endif
