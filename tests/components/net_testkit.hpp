// Shared by the tests of the torsos' networks (feedforward_net_test, recurrent_net_test):
// random inputs, and the parts two heads on a shared trunk compose to.
#pragma once
#include <gtest/gtest.h>

#include <algorithm>
#include <initializer_list>
#include <span>
#include <vector>

#include "components/nn/mlp.hpp"
#include "envs/rng/generator.hpp"

namespace erts::testing {

using NetMat = nn::Matrix<float>;

// in x n uniform values in [-1, 1] from generator `seed`.
inline NetMat random_inputs(nn::Index in, nn::Index n, std::uint64_t seed) {
  rng::Generator g(seed);
  NetMat x(in, n);
  for (nn::Index j = 0; j < n; ++j)
    for (nn::Index i = 0; i < in; ++i) x(i, j) = static_cast<float>(g.uniform(-1, 1));
  return x;
}

// Parameter blocks (a network's drawn()) as one vector, in order.
inline std::vector<float> flat(const std::vector<std::span<const float>>& blocks) {
  std::vector<float> v;
  for (const auto& b : blocks) v.insert(v.end(), b.begin(), b.end());
  return v;
}

// Heads h0 and h1 on the trunk's `features`: their outputs must be the network's (out0,
// out1); returns the sum of their dL/dfeatures for dL/douts w0 and w1 (in head order), what
// the trunk's backward pass must receive.
inline NetMat summed_head_gradients(nn::MLP<float>& h0, nn::MLP<float>& h1, const NetMat& features,
                                    const NetMat& out0, const NetMat& out1, const NetMat& w0,
                                    const NetMat& w1) {
  EXPECT_EQ(out0, h0.forward(features));
  EXPECT_EQ(out1, h1.forward(features));
  NetMat d0, d1;
  h0.backward(w0, &d0);
  h1.backward(w1, &d1);
  d0 += d1;
  return d0;
}

// The network's gradient groups are, bit for bit, the parts' gradients in this order.
inline void expect_groups(const std::vector<std::span<float>>& groups,
                          std::initializer_list<std::span<const float>> parts) {
  ASSERT_EQ(groups.size(), parts.size());
  std::size_t k = 0;
  for (const auto& p : parts) {
    EXPECT_TRUE(std::equal(groups[k].begin(), groups[k].end(), p.begin(), p.end())) << "group " << k;
    ++k;
  }
}

}  // namespace erts::testing
