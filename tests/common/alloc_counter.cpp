// The allocation counter of tests/common/alloc_counter.hpp: malloc and friends counted on the
// way to glibc's, or, under AddressSanitizer (which owns malloc), its allocation hook. Linked
// into the test executables whose tests count allocations (CMakeLists.txt), once each.
#include "tests/common/alloc_counter.hpp"

#if defined(__SANITIZE_ADDRESS__)
// Declared here: GCC's libasan exports it, but Debian ships its header only with clang.
extern "C" int __sanitizer_install_malloc_and_free_hooks(
    void (*malloc_hook)(const volatile void*, std::size_t),
    void (*free_hook)(const volatile void*));
namespace erts::testing {
void on_malloc(const volatile void*, std::size_t) { count_allocation(); }
void on_free(const volatile void*) {}
[[maybe_unused]] const int g_malloc_hooks = __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free);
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
