// Fisher-Yates shuffle from a Generator: the one permutation order every minibatch pass uses.
//
//   std::iota(order.begin(), order.end(), 0);
//   erts::rng::shuffle(std::span(order), g);
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>

#include "envs/rng/generator.hpp"

namespace erts::rng {

// Permutes s in place (Durstenfeld's Fisher-Yates, from the back): for i = n down to 2, swaps
// s[i - 1] with s[g.integers(0, i)]. n - 1 draws, none for n <= 1. This is not numpy's
// Generator.shuffle order (numpy draws each j in [0, i] by masked rejection), so a seed gives
// another permutation than np.random.default_rng(seed).shuffle.
template <class T>
void shuffle(std::span<T> s, Generator& g) {
  for (std::size_t i = s.size(); i > 1; --i) {
    const auto j = static_cast<std::size_t>(g.integers(0, static_cast<std::int64_t>(i)));
    std::swap(s[i - 1], s[j]);
  }
}

}  // namespace erts::rng
