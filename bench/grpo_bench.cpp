// GRPO's update throughput (update samples/s on one core, docs/performance.md): one minibatch step
// of components/agents/grpo exactly as it runs it with manifests/defaults/grpo.yaml (policy MLP
// 4-64-64-2 tanh, minibatch 512, CartPole's shapes): forward, log-probabilities at tau, the
// surrogate's gradient through the categorical head, backward, global-norm clip, Adam. Reports
// update samples/s (items_per_second). The forward-only variant is what an iteration whose group
// returns are all equal costs (A = 0: grpo.cpp skips the backward pass).
#include <benchmark/benchmark.h>

#include <vector>

#include "components/nn/adam.hpp"
#include "components/nn/categorical.hpp"
#include "components/nn/mlp.hpp"

namespace {

using erts::nn::Activation;
using erts::nn::Index;
using erts::nn::Matrix;
using Cat = erts::nn::Categorical<float>;

constexpr Index kIn = 4, kOut = 2, kMinibatch = 512;

struct Setup {
  erts::rng::Generator g{7};
  erts::nn::MLP<float> net{
      erts::nn::MLPConfig{.in = kIn, .out = kOut, .width = 64, .depth = 2,
                          .activation = Activation::tanh},
      g};
  erts::nn::Adam<float> adam{net.param_count(), erts::nn::AdamConfig{.lr = 3e-4}};
  Matrix<float> obs{kIn, kMinibatch};
  std::vector<int> actions = std::vector<int>(kMinibatch);
  std::vector<float> logp = std::vector<float>(kMinibatch), dlogp = std::vector<float>(kMinibatch);
  Matrix<float> dlogits;
  Setup() {
    for (Index i = 0; i < obs.size(); ++i) obs.data()[i] = static_cast<float>(g.uniform(-1, 1));
    for (auto& a : actions) a = static_cast<int>(g.integers(0, kOut));
    for (auto& d : dlogp) d = static_cast<float>(g.uniform(-1, 1)) / kMinibatch;
  }
};

void BM_GrpoMinibatchUpdate(benchmark::State& state) {
  Setup s;
  const float tau = 1.0f;
  for (auto _ : state) {
    const auto& logits = s.net.forward(s.obs);
    Cat::log_prob(logits, s.actions, tau, s.logp);
    Cat::backward(logits, s.actions, tau, s.dlogp, {}, s.dlogits);
    s.net.zero_grad();
    s.net.backward(s.dlogits);
    erts::nn::clip_grad_norm<float>(s.net.grads(), 0.5);
    s.adam.step(s.net.params(), s.net.grads());
    benchmark::DoNotOptimize(s.net.params().data());
  }
  state.SetItemsProcessed(state.iterations() * kMinibatch);
}

void BM_GrpoMinibatchForwardOnly(benchmark::State& state) {
  Setup s;
  const float tau = 1.0f;
  for (auto _ : state) {
    const auto& logits = s.net.forward(s.obs);
    Cat::log_prob(logits, s.actions, tau, s.logp);
    s.net.zero_grad();
    s.adam.step(s.net.params(), s.net.grads());
    benchmark::DoNotOptimize(s.logp.data());
  }
  state.SetItemsProcessed(state.iterations() * kMinibatch);
}

BENCHMARK(BM_GrpoMinibatchUpdate);
BENCHMARK(BM_GrpoMinibatchForwardOnly);

}  // namespace

BENCHMARK_MAIN();
