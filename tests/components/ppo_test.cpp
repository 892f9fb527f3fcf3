// ppo and its parts: advantages (GAE, and Monte Carlo = GAE with lambda 1), the objectives'
// and the clipped value loss's derivatives against finite differences, the entropy
// coefficients, the running normaliser against a two-pass mean/variance, and whole trials:
// every role variant runs, discrete and continuous, and a trial is a pure function of its seed.
// (The Gaussian and categorical heads' and the LSTM's backward passes are checked against
// finite differences in tests/nn/heads_test.cpp and tests/nn/lstm_test.cpp.)
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "components/advantage/advantage.hpp"
#include "components/agents/ppo.hpp"
#include "components/entropy/entropy.hpp"
#include "components/normalize/running.hpp"
#include "components/objective/objective.hpp"
#include "tests/components/dqn_test_context.hpp"

namespace erts {
namespace {

struct FakeRollout {
  int T, N;
  std::vector<float> r, v, last;
  std::vector<std::uint8_t> d;
  RolloutView view() const { return {T, N, r, v, d, last}; }
};

FakeRollout random_rollout(int T, int N, unsigned seed) {
  std::mt19937 g(seed);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  FakeRollout f{T, N, {}, {}, {}, {}};
  for (int i = 0; i < T * N; ++i) {
    f.r.push_back(u(g));
    f.v.push_back(u(g));
    f.d.push_back(u(g) > 0.7f ? 1 : 0);
  }
  for (int e = 0; e < N; ++e) f.last.push_back(u(g));
  return f;
}

TEST(PpoAdvantage, GaeByHandOnAShortRollout) {
  // One env, 3 steps, the episode ends after step 1; gamma 0.5, lambda 0.5.
  FakeRollout f{3, 1, {1.f, 2.f, 3.f}, {0.5f, 1.f, 2.f}, {4.f}, {0, 1, 0}};
  GaeAdvantage gae({.gamma = 0.5, .lambda = 0.5});
  std::vector<float> adv(3), ret(3);
  gae.compute(f.view(), adv, ret);
  const double d2 = 3 + 0.5 * 4 - 2;        // 3
  const double d1 = 2 - 1;                  // episode ends: no bootstrap
  const double d0 = 1 + 0.5 * 1.0 - 0.5;    // 1
  EXPECT_FLOAT_EQ(adv[2], d2);
  EXPECT_FLOAT_EQ(adv[1], d1);
  EXPECT_FLOAT_EQ(adv[0], d0 + 0.25 * d1);
  for (int i = 0; i < 3; ++i) EXPECT_FLOAT_EQ(ret[i], adv[i] + f.v[i]);
}

TEST(PpoAdvantage, MonteCarloIsGaeWithLambdaOneAndTheBootstrappedReturn) {
  const FakeRollout f = random_rollout(64, 3, 7);
  const double gamma = 0.97;
  MonteCarloAdvantage mc({.gamma = gamma});
  GaeAdvantage gae1({.gamma = gamma, .lambda = 1.0});
  std::vector<float> a_mc(f.r.size()), r_mc(f.r.size()), a_g(f.r.size()), r_g(f.r.size());
  mc.compute(f.view(), a_mc, r_mc);
  gae1.compute(f.view(), a_g, r_g);
  for (int e = 0; e < f.N; ++e) {
    // The discounted return, bootstrapped from V where the rollout cuts the episode.
    double R = f.last[static_cast<std::size_t>(e)];
    for (int t = f.T - 1; t >= 0; --t) {
      const auto i = static_cast<std::size_t>(t * f.N + e);
      R = f.r[i] + gamma * (f.d[i] ? 0.0 : R);
      EXPECT_NEAR(a_mc[i], R - f.v[i], 1e-4) << "t " << t << " e " << e;
      EXPECT_EQ(a_mc[i], a_g[i]);
      EXPECT_EQ(r_mc[i], r_g[i]);
    }
  }
}

double fd(const std::function<double(double)>& f, double x, double h = 1e-6) {
  return (f(x + h) - f(x - h)) / (2 * h);
}

TEST(PpoObjective, ClippedSurrogateDerivativeMatchesFiniteDifferences) {
  PpoClipObjective ppo({.clip = 0.2, .clip_value = true});
  std::mt19937 g(3);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  int clipped = 0;
  for (int k = 0; k < 400; ++k) {
    const double logp_old = u(g), logp = logp_old + u(g), adv = 4 * u(g);
    double grad = 0;
    ppo.loss(logp, logp_old, adv, &grad);
    const double r = std::exp(logp - logp_old);
    if (std::abs(std::abs(r - 1) - 0.2) < 1e-4) continue;  // the kink
    const double num = fd([&](double x) { return ppo.loss(x, logp_old, adv, nullptr); }, logp);
    EXPECT_NEAR(grad, num, 1e-6 * (1 + std::abs(num)));
    if (grad == 0) ++clipped;
  }
  EXPECT_GT(clipped, 20);  // both branches were exercised
  // At the old policy, L = -A and dL/dlogp = -A.
  double grad = 0;
  EXPECT_DOUBLE_EQ(ppo.loss(0.3, 0.3, 2.0, &grad), -2.0);
  EXPECT_DOUBLE_EQ(grad, -2.0);
}

TEST(PpoObjective, VanillaPolicyGradientIsMinusLogpTimesAdvantage) {
  VanillaPgObjective pg({.epochs = 1});
  double grad = 0;
  EXPECT_DOUBLE_EQ(pg.loss(-1.5, 123.0, 2.0, &grad), 3.0);
  EXPECT_DOUBLE_EQ(grad, -2.0);
  EXPECT_EQ(pg.epochs(), 1);
  EXPECT_FALSE(pg.value_clip());
}

TEST(PpoObjective, ClippedValueLossDerivativeMatchesFiniteDifferences) {
  std::mt19937 g(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int branch_clipped = 0, branch_flat = 0;  // clipping on: unclipped term / clipped term won
  for (int k = 0; k < 1000; ++k) {
    const double v_old = u(g), v = v_old + u(g), ret = 2 * u(g), c = 0.2;
    for (const std::optional<double> clip : {std::optional<double>(), std::optional<double>(c)}) {
      double grad = 0;
      value_loss(v, v_old, ret, clip, &grad);
      if (clip && std::abs(std::abs(v - v_old) - c) < 1e-4) continue;
      const double dv = std::clamp(v - v_old, -c, c), dc = v_old + dv - ret;
      if (clip && std::abs((v - ret) * (v - ret) - dc * dc) < 1e-4) continue;  // the max's kink
      const double num = fd([&](double x) { return value_loss(x, v_old, ret, clip, nullptr); }, v);
      EXPECT_NEAR(grad, num, 1e-6 * (1 + std::abs(num)));
      // With clipping, the clipped term wins only outside the clip range (inside, V_c = V),
      // where it is flat in V.
      if (clip) ++(grad == 0 ? branch_flat : branch_clipped);
    }
  }
  EXPECT_GT(branch_clipped, 20);
  EXPECT_GT(branch_flat, 20);
}

TEST(PpoEntropy, CoefficientsPerKind) {
  EXPECT_EQ(EntropyBonus(EntropyBonus::Kind::none, {.coef = 0.5}).coef(2.0), 0.0);
  EXPECT_EQ(EntropyBonus(EntropyBonus::Kind::fixed, {.coef = 0.5}).coef(2.0), 0.5);
  EXPECT_EQ(EntropyBonus(EntropyBonus::Kind::tau_coupled, {.coef = 0.5}).coef(2.0), 1.0);
}

TEST(PpoNormalize, RunningStatisticsMatchTwoPassMeanAndVariance) {
  std::mt19937 g(11);
  std::normal_distribution<double> n(3.0, 2.0);
  RunningMeanStd rms(2);
  std::vector<double> xs;
  for (int k = 0; k < 5000; ++k) {
    const double x[2] = {n(g), -n(g)};
    xs.push_back(x[0]);
    rms.update(std::span<const double>(x, 2));
  }
  double mean = 0, var = 0;
  for (double x : xs) mean += x;
  mean /= static_cast<double>(xs.size());
  for (double x : xs) var += (x - mean) * (x - mean);
  var /= static_cast<double>(xs.size());
  // The prior (mean 0, var 1, count 1e-4) shifts the statistics by O(1e-4 / n).
  EXPECT_NEAR(rms.mean[0], mean, 1e-6);
  EXPECT_NEAR(rms.var[0], var, 1e-5);
  EXPECT_NEAR(rms.mean[1], -rms.mean[0], 0.2);

  Normalizer norm({.obs = true, .reward = true, .clip_obs = 10, .clip_reward = 10, .epsilon = 1e-8},
                  1, 1, 0.9);
  const float big = 1e6f;
  float out = 0;
  norm.observe_obs(std::span<const float>(&big, 1), std::span<float>(&out, 1));
  EXPECT_LE(out, 10.f);  // clipped
  const double r = norm.reward(0, 5.0, false);
  EXPECT_LE(std::abs(r), 10.0);
  const auto s = norm.state();
  Normalizer copy({}, 1, 1, 0.9);
  copy.set_state(s);
  EXPECT_EQ(copy.state(), s);
}

// --- Whole trials. ---

TrialConfig ppo_config(const std::string& env, std::int64_t budget,
                       std::vector<std::pair<std::string, std::string>> extra) {
  std::vector<std::pair<std::string, std::string>> kv = {
      {"env.type", env},
      {"agent.type", "ppo"},
      {"agent.num_envs", "2"},
      {"agent.num_steps", "64"},
      {"agent.num_minibatches", "2"},
      {"agent.update_epochs", "2"},
      {"budget.env_steps", std::to_string(budget)}};
  kv.insert(kv.end(), extra.begin(), extra.end());
  return testing::make_config(kv);
}


struct Variant {
  const char* name;
  const char* env;
  std::vector<std::pair<std::string, std::string>> extra;
};

class PpoVariants : public ::testing::TestWithParam<Variant> {};

TEST_P(PpoVariants, RunsAndIsAPureFunctionOfTheSeed) {
  const Variant& v = GetParam();
  const TrialConfig cfg = ppo_config(v.env, 512, v.extra);
  TrialLog log;
  const std::string a = testing::train_digest(cfg, 1, &log), b = testing::train_digest(cfg, 1), c = testing::train_digest(cfg, 2);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  ASSERT_NE(log.find("approx_kl"), nullptr);
  EXPECT_EQ(log.find("approx_kl")->y.size(), 4u);  // 512 / (2 x 64) iterations
  for (const auto& [name, s] : log.curves())
    for (double y : s.y) EXPECT_TRUE(std::isfinite(y)) << name;
}

INSTANTIATE_TEST_SUITE_P(
    Roles, PpoVariants,
    ::testing::Values(
        Variant{"mlp", "CartPole-v1", {}},
        Variant{"lstm", "CartPole-v1", {{"torso.type", "lstm"}, {"torso.hidden", "8"}}},
        Variant{"lstm_separate_critic", "CartPole-v1",
                {{"torso.type", "lstm"}, {"torso.hidden", "8"}, {"torso.shared_critic", "false"}}},
        Variant{"vanilla_pg", "CartPole-v1", {{"objective.type", "vanilla_pg"}}},
        Variant{"monte_carlo", "CartPole-v1", {{"advantage.type", "monte_carlo"}}},
        Variant{"prioritized_k2", "CartPole-v1",
                {{"replay.type", "prioritized"}, {"agent.replay_rollouts", "2"}}},
        Variant{"prioritized_lstm", "CartPole-v1",
                {{"replay.type", "prioritized"}, {"torso.type", "lstm"}, {"torso.hidden", "8"}}},
        Variant{"tau_coupled_erts", "CartPole-v1",
                {{"entropy.type", "tau_coupled"},
                 {"temperature.type", "erts"},
                 {"temperature.signal", "td_error"},
                 {"temperature.kappa", "1.0"},
                 {"temperature.tau_min", "0.5"},
                 {"temperature.tau_max", "1.5"}}},
        Variant{"normalize", "Pendulum-v1", {{"normalize.type", "running"}}},
        Variant{"continuous_lstm", "Pendulum-v1",
                {{"torso.type", "lstm"}, {"torso.hidden", "8"}, {"normalize.type", "running"}}},
        Variant{"continuous_tau", "MountainCarContinuous-v0",
                {{"temperature.type", "fixed"}, {"temperature.tau", "0.5"},
                 {"entropy.type", "tau_coupled"}}}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(PpoAgent, EachFactorChangesTheRun) {
  // A component that does nothing would be a silent wrong answer in a study: with the
  // defaults, every role choice the paper ablates changes the digest.
  const std::string base = testing::train_digest(ppo_config("CartPole-v1", 256, {{"entropy.type", "fixed"}}), 0);
  for (const auto& extra : std::vector<std::vector<std::pair<std::string, std::string>>>{
           {{"entropy.type", "none"}},
           {{"entropy.type", "fixed"}, {"objective.type", "vanilla_pg"}},
           {{"entropy.type", "fixed"}, {"advantage.type", "monte_carlo"}},
           {{"entropy.type", "fixed"}, {"torso.type", "lstm"}},
           {{"entropy.type", "fixed"}, {"replay.type", "prioritized"}},
           {{"entropy.type", "fixed"}, {"torso.type", "mlp"}, {"torso.width", "16"}}})
    EXPECT_NE(testing::train_digest(ppo_config("CartPole-v1", 256, extra), 0), base) << extra.back().first;
}

}  // namespace
}  // namespace erts
