// Torso mlp_shared (components/torso/mlp_shared_torso.hpp): its gradients against central
// differences (tanh, so no kink), infer and single against forward, torso mlp's network with
// one head, and whole trials under ppo (two heads on the trunk), dqn and grpo that run and are
// a pure function of their seed.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "components/torso/mlp_shared_torso.hpp"
#include "components/torso/mlp_torso.hpp"
#include "tests/components/dqn_test_context.hpp"
#include "tests/components/net_testkit.hpp"

namespace {
using namespace erts;
using erts::testing::flat;
using erts::testing::random_inputs;
using Mat = FeedForwardNet::Mat;


const NetRequest kTwoHeads{.obs_shape = {3}, .heads = {{.out = 2, .gain = 0.01}, {.out = 1, .gain = 1.0}},
                           .where = "torso"};

std::unique_ptr<FeedForwardNet> small_net(nn::Activation a, std::uint64_t seed) {
  MlpSharedTorso t;
  t.config.width = 4;
  t.config.activation = a;
  rng::Generator g(seed);
  return t.feedforward(kTwoHeads, g);
}

// L = sum(w0 .* head0) + sum(w1 .* head1), every parameter.
TEST(MlpShared, GradientsOfBothHeadsMatchFiniteDifferences) {
  auto net = small_net(nn::Activation::tanh, 1);
  const Mat x = random_inputs(3, 5, 2) * 2.0f;
  const Mat w0 = random_inputs(2, 5, 3), w1 = random_inputs(1, 5, 4);
  auto loss = [&](FeedForwardNet& n) {
    n.forward(x);
    double l = 0;
    for (nn::Index j = 0; j < 5; ++j) {
      for (nn::Index i = 0; i < 2; ++i) l += double(w0(i, j)) * n.out(0)(i, j);
      l += double(w1(0, j)) * n.out(1)(0, j);
    }
    return l;
  };
  net->zero_grad();
  loss(*net);
  const Mat* const d[] = {&w0, &w1};
  net->backward(d);
  const auto grads = net->groups(true);
  // one group per head, then the trunk
  ASSERT_EQ(grads.size(), 3u);
  for (std::size_t g = 0; g < grads.size(); ++g)
    for (std::size_t i = 0; i < grads[g].size(); ++i) {
      auto plus = net->clone(), minus = net->clone();
      const float h = 1e-2f;
      plus->groups(false)[g][i] += h;
      minus->groups(false)[g][i] -= h;
      const double fd = (loss(*plus) - loss(*minus)) / (2.0 * h);
      EXPECT_NEAR(grads[g][i], fd, 1e-3 + 1e-2 * std::abs(fd)) << "group " << g << " parameter " << i;
    }
}

TEST(MlpShared, InferAndSingleAreForwardsColumns) {
  for (nn::Activation a : {nn::Activation::tanh, nn::Activation::relu}) {
    auto net = small_net(a, 5);
    const Mat x = random_inputs(3, 6, 6);
    net->forward(x);
    Mat i0(2, 6), i1(1, 6);
    float* const outs[] = {i0.data(), i1.data()};
    net->infer(x.data(), 6, outs);
    EXPECT_EQ(i0, net->out(0));
    EXPECT_EQ(i1, net->out(1));
    const std::vector<float> col(x.col(4).data(), x.col(4).data() + 3);
    EXPECT_EQ(Mat(net->single(0, col)), Mat(i0.col(4)));
  }
}

// With one head the trunk and its head are torso mlp's network, layer for layer.
TEST(MlpShared, WithOneHeadItIsTorsoMlpsNetwork) {
  const NetRequest one{.obs_shape = {3}, .heads = {{.out = 2, .gain = 1.0}}, .where = "torso"};
  MlpSharedTorso shared;
  MlpTorso mlp;
  mlp.config.activation = nn::Activation::tanh;
  rng::Generator a(9), b(9);
  auto s = shared.feedforward(one, a);
  auto m = mlp.feedforward(one, b);
  EXPECT_EQ(flat(s->drawn()), flat(m->drawn()));
  const Mat x = random_inputs(3, 4, 1), w = random_inputs(2, 4, 2);
  s->forward(x);
  m->forward(x);
  EXPECT_EQ(s->out(0), m->out(0));
  s->zero_grad();
  m->zero_grad();
  const Mat* const d[] = {&w};
  s->backward(d);
  m->backward(d);
  auto gs = s->groups(true), gm = m->groups(true);
  ASSERT_EQ(gs.size(), 2u);  // the head, then the trunk; mlp: one network
  std::vector<float> shared_grads(gs[1].begin(), gs[1].end());
  shared_grads.insert(shared_grads.end(), gs[0].begin(), gs[0].end());
  EXPECT_EQ(shared_grads, std::vector<float>(gm[0].begin(), gm[0].end()));
}

TEST(MlpShared, TrialsUnderEveryAgentRunAndArePureFunctionsOfTheSeed) {
  using erts::testing::make_config;
  using erts::testing::train_digest;
  const std::vector<std::vector<std::pair<std::string, std::string>>> trials = {
      {{"env.type", "CartPole-v1"}, {"agent.type", "ppo"}, {"agent.num_envs", "2"},
       {"agent.num_steps", "128"}, {"agent.num_minibatches", "4"}, {"torso.type", "mlp_shared"},
       {"budget.env_steps", "1024"}},
      {{"env.type", "Pendulum-v1"}, {"agent.type", "ppo"}, {"agent.num_envs", "2"},
       {"agent.num_steps", "128"}, {"agent.num_minibatches", "4"}, {"torso.type", "mlp_shared"},
       {"budget.env_steps", "1024"}},
      {{"env.type", "CartPole-v1"}, {"agent.type", "dqn"}, {"torso.type", "mlp_shared"},
       {"replay.type", "uniform"}, {"temperature.type", "fixed"}, {"agent.learning_starts", "100"},
       {"budget.env_steps", "1024"}},
      {{"env.type", "CartPole-v1"}, {"agent.type", "grpo"}, {"agent.group_size", "2"},
       {"torso.type", "mlp_shared"}, {"temperature.type", "fixed"}, {"budget.iterations", "2"}}};
  for (const auto& kv : trials) {
    const TrialConfig cfg = make_config(kv);
    const std::int64_t budget = 1024;  // dqn's (ppo and grpo read theirs from the configuration)
    const std::string d0 = train_digest(cfg, 0, nullptr, budget);
    EXPECT_EQ(train_digest(cfg, 0, nullptr, budget), d0) << kv[1].second << " on " << kv[0].second;
    EXPECT_NE(train_digest(cfg, 1, nullptr, budget), d0) << kv[1].second << " on " << kv[0].second;
  }
}

}  // namespace
