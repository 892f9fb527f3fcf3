// The per-step paths (MLP::forward_single, LSTM::step_single, head sampling) allocate
// nothing on the heap. Every heap allocation of the process is counted: malloc and friends
// are interposed (Eigen allocates with std::malloc, not operator new); under AddressSanitizer,
// which owns malloc, its allocation hook counts instead.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <functional>
#include <vector>

#include "components/nn/categorical.hpp"
#include "components/nn/gaussian.hpp"
#include "components/nn/lstm.hpp"
#include "components/nn/mlp.hpp"

#include "tests/common/alloc_counter.hpp"

namespace erts::nn {
namespace {

using erts::testing::allocations_in;

TEST(NoHeapAllocation, CounterSeesEigenAndNewAllocations) {
  // The counter must see the allocations it is meant to rule out, or the tests below prove
  // nothing.
  EXPECT_GT(allocations_in([] {
              Vector<float> v = Vector<float>::Zero(1000);
              ASSERT_EQ(v.size(), 1000);
            }),
            0);
  EXPECT_GT(allocations_in([] { std::vector<int> v(10); }), 0);
}

TEST(NoHeapAllocation, MlpForwardSingleAndCategoricalSample) {
  rng::Generator g(1), explore(2);
  for (Activation act : {Activation::relu, Activation::tanh}) {
    MLP<float> q(MLPConfig{.in = 4, .out = 2, .width = 64, .depth = 2, .activation = act}, g);
    const std::vector<float> obs{0.01f, -0.2f, 0.03f, 0.4f};
    q.forward_single(std::span<const float>(obs));
    int total = 0;
    EXPECT_EQ(allocations_in([&] {
                for (int i = 0; i < 100; ++i) {
                  const Vector<float>& out = q.forward_single(std::span<const float>(obs));
                  total += Categorical<float>::sample(out, 0.5f, explore);
                  total += Categorical<float>::argmax(out);
                }
              }),
              0);
    EXPECT_GE(total, 0);
  }
  MLP<double> d(MLPConfig{.in = 4, .out = 3, .width = 64, .depth = 2}, g);
  const std::vector<double> obs{0.1, 0.2, 0.3, 0.4};
  EXPECT_EQ(allocations_in([&] { d.forward_single(std::span<const double>(obs)); }), 0);
}

TEST(NoHeapAllocation, LstmStepSingleAndGaussianSample) {
  rng::Generator g(3), explore(4);
  LSTM<float> lstm(LSTMConfig{.in = 4, .hidden = 128}, g);
  Vector<float> h = Vector<float>::Zero(128), c = h, mean = Vector<float>::Zero(2),
                log_std = Vector<float>::Constant(2, -0.5f), action(2);
  const std::vector<float> obs{0.1f, 0.2f, 0.3f, 0.4f};
  EXPECT_EQ(allocations_in([&] {
              for (int i = 0; i < 50; ++i) {
                lstm.step_single(std::span<const float>(obs), h, c);
                mean = h.head(2);
                Gaussian<float>::sample(mean, log_std, explore, action);
              }
            }),
            0);
  EXPECT_TRUE(h.allFinite());
}

}  // namespace
}  // namespace erts::nn
