// Boltzmann (softmax) action selection over Q-values: P(a) = exp(Q_a / tau) / sum_b exp(Q_b / tau),
// and greedy argmax. Computed in double with the max subtracted (no overflow at small tau);
// one uniform draw per sample, inverted through the cumulative sums in action order.
#pragma once
#include <cmath>
#include <stdexcept>

#include "components/nn/tensor.hpp"
#include "envs/rng/generator.hpp"

namespace erts {

// First index of the largest value (numpy's argmax).
template <class V>
int argmax(const V& q) {
  int best = 0;
  for (int i = 1; i < static_cast<int>(q.size()); ++i)
    if (q[i] > q[best]) best = i;
  return best;
}

template <class V>
int sample_boltzmann(const V& q, double tau, rng::Generator& g) {
  const int n = static_cast<int>(q.size());
  const double qmax = static_cast<double>(q[argmax(q)]);
  // n is the action count (small): a fixed stack buffer, no allocation.
  constexpr int kMax = 64;
  double w[kMax];
  if (n > kMax) throw std::invalid_argument("sample_boltzmann: more than 64 actions");
  double sum = 0.0;
  for (int i = 0; i < n; ++i) sum += w[i] = std::exp((static_cast<double>(q[i]) - qmax) / tau);
  const double u = g.random() * sum;
  double c = 0.0;
  for (int i = 0; i < n; ++i) {
    c += w[i];
    if (u < c) return i;
  }
  return n - 1;  // u == sum by rounding
}

}  // namespace erts
