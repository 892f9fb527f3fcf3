// REINFORCE's pieces: returns-to-go, the batch's advantages, the loss and its gradient through
// a policy network (against central finite differences); the agent trained on CartPole-v1:
// deterministic, within its budget, its temperature driven by the signal it provides.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "components/agents/reinforce.hpp"
#include "components/nn/categorical.hpp"
#include "components/nn/mlp.hpp"
#include "dqn_test_context.hpp"
#include "tests/nn/gradcheck.hpp"

namespace erts {
namespace {

TEST(ReinforceReturns, HandMadeEpisode) {
  // rewards 1, 0, 2 at gamma 0.5: G_2 = 2, G_1 = 0 + 0.5 * 2 = 1, G_0 = 1 + 0.5 * 1 = 1.5
  const std::vector<double> r = {1, 0, 2};
  EXPECT_EQ(ReinforceAgent::returns_to_go(r, 0.5), (std::vector<double>{1.5, 1, 2}));
  EXPECT_EQ(ReinforceAgent::returns_to_go(r, 1.0), (std::vector<double>{3, 2, 2}));
  EXPECT_TRUE(ReinforceAgent::returns_to_go(std::vector<double>{}, 0.9).empty());
}

TEST(ReinforceAdvantages, StandardisedWithBesselsStd) {
  // 1, 2, 3, 6: mean 3, sample variance (4 + 1 + 0 + 9) / 3
  const std::vector<double> g = {1, 2, 3, 6};
  const std::vector<double> a = ReinforceAgent::advantages(g, true);
  const double s = std::sqrt(14.0 / 3.0) + std::numeric_limits<float>::epsilon();
  ASSERT_EQ(a.size(), 4u);
  EXPECT_NEAR(a[0], -2 / s, 1e-12);
  EXPECT_NEAR(a[2], 0.0, 1e-12);
  EXPECT_NEAR(a[3], 3 / s, 1e-12);
  EXPECT_NEAR(std::accumulate(a.begin(), a.end(), 0.0), 0.0, 1e-12);
  // One step, or equal returns: no spread, advantage 0 (not NaN).
  EXPECT_EQ(ReinforceAgent::advantages(std::vector<double>{7}, true), (std::vector<double>{0}));
  for (double x : ReinforceAgent::advantages(std::vector<double>{5, 5, 5}, true)) EXPECT_EQ(x, 0.0);
  // Without normalize: the returns-to-go themselves.
  EXPECT_EQ(ReinforceAgent::advantages(g, false), g);
}

// The chain the agent's update runs: MLP -> categorical log-prob at tau -> the REINFORCE loss
// over 2 episodes' steps; the gradient by every parameter against central differences.
TEST(ReinforceLoss, PolicyGradientMatchesFiniteDifferences) {
  using Cat = nn::Categorical<double>;
  const nn::MLPConfig cfg{.in = 3, .out = 3, .width = 5, .depth = 1,
                          .activation = nn::Activation::tanh};
  rng::Generator g(11);
  nn::MLP<double> net(cfg, g);
  const int B = 7, episodes = 2;
  nn::Matrix<double> x(3, B);
  for (int j = 0; j < B; ++j)
    for (int i = 0; i < 3; ++i) x(i, j) = g.uniform(-1, 1);
  const std::vector<int> actions = {0, 2, 1, 1, 0, 2, 2};
  const std::vector<double> adv = {1.2, -0.4, 0.8, -1.5, 0.3, 0.9, -0.2};
  const double tau = 0.8;
  auto loss = [&](nn::MLP<double>& n, std::vector<double>& dlogp) {
    std::vector<double> lp(B);
    Cat::log_prob(n.forward(x), actions, tau, lp);
    return ReinforceAgent::loss<double>(lp, adv, episodes, dlogp);
  };
  std::vector<double> dlogp(B), scratch(B);
  const double l0 = loss(net, dlogp);
  for (int j = 0; j < B; ++j) EXPECT_EQ(dlogp[j], -adv[j] / episodes);
  EXPECT_TRUE(std::isfinite(l0));
  nn::Matrix<double> dlogits;
  Cat::backward(net.forward(x), actions, tau, dlogp, {}, dlogits);
  net.zero_grad();
  net.backward(dlogits);
  const std::vector<double> grad(net.grads().begin(), net.grads().end());
  nn::testing::expect_gradient(net.params(), grad, [&] { return loss(net, scratch); },
                               "reinforce loss");
}

TrialConfig cartpole(std::int64_t budget, std::vector<std::pair<std::string, std::string>> extra) {
  std::vector<std::pair<std::string, std::string>> kv = {
      {"env.type", "CartPole-v1"}, {"agent.type", "reinforce"},
      {"budget.env_steps", std::to_string(budget)}};
  kv.insert(kv.end(), extra.begin(), extra.end());
  return testing::make_config(kv);
}

// Trains the agent of `cfg` (seed 0) on a TestContext, evaluating every `eval_every` env steps
// through act() with the behaviour policy; the trained agent and its log.
std::unique_ptr<Agent> trained(const TrialConfig& cfg, std::int64_t budget, TrialLog& log,
                               std::int64_t eval_every = 0) {
  testing::TestContext ctx(cfg, 0, budget, eval_every);
  auto agent = component_registry().make<Agent>("agent", ctx.config().at("agent"),
                                                BuildContext{.config = &ctx.config()});
  agent->train(ctx);
  log = ctx.log();
  return agent;
}

TEST(ReinforceTrain, DeterministicWithinItsBudget) {
  const std::int64_t budget = 3000;
  TrialLog log;
  const std::string d0 = testing::train_digest(cartpole(budget, {}), 0, &log, budget);
  EXPECT_EQ(testing::train_digest(cartpole(budget, {}), 0, nullptr, budget), d0);
  EXPECT_NE(testing::train_digest(cartpole(budget, {}), 1, nullptr, budget), d0);
  EXPECT_NE(testing::train_digest(cartpole(budget, {{"agent.normalize", "false"}}), 0, nullptr, budget),
            d0);
  // Every finished episode is logged; the lengths add up to at most the budget, and an update
  // follows each episode (one episode per update) but one that ends at the budget.
  const Series* len = log.find("length");
  const Series* loss = log.find("loss");
  ASSERT_NE(len, nullptr);
  ASSERT_NE(loss, nullptr);
  EXPECT_GT(len->y.size(), 10u);
  const double steps = std::accumulate(len->y.begin(), len->y.end(), 0.0);
  EXPECT_LE(steps, static_cast<double>(budget));
  EXPECT_EQ(len->x.back(), steps);
  EXPECT_GE(loss->y.size() + 1, len->y.size());
  EXPECT_LE(loss->y.size(), len->y.size());
  for (double tau : log.find("tau")->y) EXPECT_EQ(tau, 1.0);  // the role default: fixed at 1
}

// act() samples softmax(logits / tau) at the temperature's tau: near-greedy at tau 1e-4, near
// uniform at tau 1e4; evaluation during training goes through it.
TEST(ReinforceTrain, ActSamplesAtTheTemperaturesTau) {
  TrialLog log;
  auto cold = trained(cartpole(2000, {{"temperature.type", "fixed"}, {"temperature.tau", "1e-4"}}),
                      2000, log, 1000);
  ASSERT_NE(log.find("eval_return"), nullptr);
  EXPECT_EQ(log.find("eval_return")->y.size(), 2u);
  rng::Generator g(3);
  std::vector<float> obs(4);
  int agree = 0;
  for (int i = 0; i < 200; ++i) {
    for (float& o : obs) o = static_cast<float>(g.uniform(-0.2, 0.2));
    agree += cold->act(obs, false, g) == cold->act(obs, true, g) ? 1 : 0;
  }
  EXPECT_GE(agree, 198);
  auto hot = trained(cartpole(2000, {{"temperature.type", "fixed"}, {"temperature.tau", "1e4"}}),
                     2000, log);
  int ones = 0;
  for (int i = 0; i < 4000; ++i) ones += hot->act(obs, false, g);
  EXPECT_NEAR(ones / 4000.0, 0.5, 0.05);
}

// The update differentiates log pi at the tau that sampled the batch: at tau 1e-30 the policy
// is deterministic in float (p = 1 for the sampled action), so every score-function gradient
// is exactly 0 and Adam leaves every parameter as it was drawn. An update at another tau
// (tau 1 here) moves them.
TEST(ReinforceTrain, TheUpdateIsAtTheTauThatSampled) {
  TrialLog log;
  const auto cold = [](std::int64_t budget) {
    return cartpole(budget, {{"temperature.type", "fixed"}, {"temperature.tau", "1e-30"}});
  };
  const std::vector<double> drawn = trained(cold(1), 1, log)->parameters();  // no update yet
  EXPECT_EQ(trained(cold(2000), 2000, log)->parameters(), drawn);
  EXPECT_GT(log.find("loss")->y.size(), 5u);
  EXPECT_NE(trained(cartpole(2000, {}), 2000, log)->parameters(), drawn);
}

// The signal is the spread of the batch's returns-to-go: with window 1 the temperature's d is
// the last batch's, which CartPole's rewards (1 a step) give from the episodes' lengths alone.
TEST(ReinforceTrain, ItsTemperatureReadsTheSpreadOfTheReturns) {
  const std::int64_t budget = 3000;
  const double gamma = 0.99;
  TrialLog log;
  trained(cartpole(budget, {{"agent.episodes", "3"},
                            {"temperature.type", "erts"},
                            {"temperature.signal", "mean_abs_advantage"},
                            {"temperature.tau_min", "0.5"},
                            {"temperature.tau_max", "1.5"},
                            {"temperature.kappa", "10"},
                            {"temperature.window", "1"}}),
          budget, log);
  const Series* sig = log.find("signal");
  const Series* tau = log.find("tau");
  const Series* len = log.find("length");
  ASSERT_NE(sig, nullptr);
  ASSERT_NE(tau, nullptr);
  ASSERT_GE(sig->y.size(), 5u);
  EXPECT_LE(sig->y.size(), len->y.size() / 3);  // one update per 3 finished episodes
  for (std::size_t k = 0; k < sig->y.size(); ++k) {
    std::vector<double> g;
    for (std::size_t e = 3 * k; e < 3 * k + 3; ++e) {
      const int L = static_cast<int>(len->y[e]);
      for (int t = 0; t < L; ++t) g.push_back((1 - std::pow(gamma, L - t)) / (1 - gamma));
    }
    const double mean = std::accumulate(g.begin(), g.end(), 0.0) / static_cast<double>(g.size());
    double spread = 0;
    for (double x : g) spread += std::abs(x - mean);
    spread /= static_cast<double>(g.size());
    EXPECT_NEAR(sig->y[k], spread, 1e-9 * spread) << "update " << k;
    // Eq. 1 on it; the tau logged beside it is the one that sampled the batch (the previous d's).
    if (k + 1 < tau->y.size()) {
      EXPECT_NEAR(tau->y[k + 1], 0.5 + 1.0 * spread / (spread + 10), 1e-12) << "update " << k;
    }
  }
}

}  // namespace
}  // namespace erts
