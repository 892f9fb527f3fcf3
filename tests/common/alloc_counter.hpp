// Counts every heap allocation of a test process, for the tests that prove a per-step path
// allocates nothing. The counting is tests/common/alloc_counter.cpp, which the test executables
// that include this header link (CMakeLists.txt): it defines malloc and friends (Eigen
// allocates with std::malloc; operator new goes through malloc). Under AddressSanitizer, which
// owns malloc, its allocation hook counts instead.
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
