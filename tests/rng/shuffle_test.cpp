// rng::shuffle: a permutation, a pure function of the generator's state, the loop
// for i = n down to 2: swap(s[i - 1], s[integers(0, i)]), and pinned on small cases.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <span>
#include <utility>
#include <vector>

#include "envs/rng/shuffle.hpp"

namespace {
using erts::rng::Generator;

std::vector<int> iota(int n) {
  std::vector<int> v(static_cast<std::size_t>(n));
  std::iota(v.begin(), v.end(), 0);
  return v;
}

TEST(Shuffle, IsAPermutation) {
  Generator g(7);
  for (int n : {0, 1, 2, 3, 10, 257}) {
    std::vector<int> v = iota(n);
    erts::rng::shuffle(std::span(v), g);
    std::vector<int> sorted = v;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(sorted, iota(n)) << "n " << n;
  }
}

TEST(Shuffle, SameSeedSameSequence) {
  Generator a(3), b(3), c(4);
  std::vector<int> va = iota(50), vb = iota(50), vc = iota(50);
  for (int k = 0; k < 3; ++k) {  // successive shuffles continue the same stream
    erts::rng::shuffle(std::span(va), a);
    erts::rng::shuffle(std::span(vb), b);
    erts::rng::shuffle(std::span(vc), c);
    EXPECT_EQ(va, vb);
    EXPECT_NE(va, vc);
  }
  // The generators drew the same numbers: they are in the same state.
  EXPECT_EQ(a.save(), b.save());
}

TEST(Shuffle, DrawsNMinusOneIntegersFromTheBack) {
  // for i = n down to 2: swap(s[i - 1], s[integers(0, i)]), element types of any size.
  for (std::uint64_t seed : {0u, 1u, 99u}) {
    Generator g(seed), ref(seed);
    std::vector<std::pair<int, int>> v, w;
    for (int i = 0; i < 33; ++i) v.push_back({i, -i});
    w = v;
    erts::rng::shuffle(std::span(v), g);
    for (std::size_t i = w.size(); i > 1; --i)
      std::swap(w[i - 1], w[static_cast<std::size_t>(ref.integers(0, static_cast<std::int64_t>(i)))]);
    EXPECT_EQ(v, w) << "seed " << seed;
    EXPECT_EQ(g.save(), ref.save()) << "seed " << seed;
  }
  // n <= 1 draws nothing.
  Generator g(5), untouched(5);
  std::vector<int> one = {4};
  erts::rng::shuffle(std::span(one), g);
  EXPECT_EQ(one, std::vector<int>{4});
  EXPECT_EQ(g.save(), untouched.save());
}

TEST(Shuffle, PinnedSmallCases) {
  // The permutations the minibatch passes of ppo, grpo, the world model and the uncertainty
  // net draw: a change here changes every digest of a run that shuffles.
  std::vector<int> v = iota(8);
  Generator g0(0);
  erts::rng::shuffle(std::span(v), g0);
  EXPECT_EQ(v, (std::vector<int>{5, 2, 0, 7, 1, 3, 4, 6}));
  v = iota(8);
  Generator g42(42);
  erts::rng::shuffle(std::span(v), g42);
  EXPECT_EQ(v, (std::vector<int>{6, 7, 4, 1, 2, 3, 5, 0}));
}

}  // namespace
