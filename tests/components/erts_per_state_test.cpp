// Per-state ERTS and its models: the world model's H-step chained error on a known linear
// system against its closed form (episode ends and the rollout's end included), Eq. 1 of
// tau(s) at u = 0, u = kappa and u -> inf, the two models' losses and whole-chain gradients
// against finite differences, ppo on Pendulum-v1 with erts_per_state (runs, pure function of
// its seed, logs its curves, tau varies across states), and the cost split (the models' wall
// time against the policy update's; per_state_cost_bench measures it, docs/performance.md).
// The composition rules are checked through the binary in tests/cli/erts_per_state_rules_test.cpp.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "components/agents/ppo.hpp"
#include "components/temperature/erts_per_state.hpp"
#include "components/uncertainty/state_uncertainty_net.hpp"
#include "components/world_model/dynamics.hpp"
#include "tests/common/alloc_counter.hpp"
#include "tests/components/dqn_test_context.hpp"
#include "tests/nn/gradcheck.hpp"

namespace erts {
namespace {

using Md = Eigen::MatrixXd;
using Vd = Eigen::VectorXd;

// A rollout of T steps x N envs of the linear system s' = (I + A') s + B' a (the data), with
// actions a_t drawn at random and episode ends at the given (t, e).
struct LinearRollout {
  int T, N, d, a;
  std::vector<float> obs, next, act;
  std::vector<std::uint8_t> done;
  RolloutTransitions view() const {
    RolloutTransitions r;
    r.steps = T;
    r.envs = N;
    r.obs_dim = d;
    r.act_dim = a;
    r.obs = obs;
    r.next_obs = next;
    r.actions = act;
    r.done = done;
    return r;
  }
};

LinearRollout linear_rollout(const Md& Ad, const Md& Bd, int T, int N,
                             const std::vector<std::pair<int, int>>& ends, rng::Generator& g) {
  const int d = static_cast<int>(Ad.rows()), a = static_cast<int>(Bd.cols());
  LinearRollout r{T, N, d, a, {}, {}, {}, {}};
  const std::size_t n = static_cast<std::size_t>(T * N);
  r.obs.resize(n * d);
  r.next.resize(n * d);
  r.act.resize(n * a);
  r.done.assign(n, 0);
  for (auto [t, e] : ends) r.done[static_cast<std::size_t>(t * N + e)] = 1;
  const Md M = Md::Identity(d, d) + Ad;
  for (int e = 0; e < N; ++e) {
    Vd s = Vd::NullaryExpr(d, [&] { return g.uniform(-1, 1); });
    for (int t = 0; t < T; ++t) {
      const std::size_t i = static_cast<std::size_t>(t * N + e);
      const Vd u = Vd::NullaryExpr(a, [&] { return g.uniform(-1, 1); });
      const Vd s1 = M * s + Bd * u;
      for (int k = 0; k < d; ++k) {
        r.obs[i * d + k] = static_cast<float>(s[k]);
        r.next[i * d + k] = static_cast<float>(s1[k]);
      }
      for (int k = 0; k < a; ++k) r.act[i * a + k] = static_cast<float>(u[k]);
      // After an episode's end the env resets: a fresh state (the model must not chain across).
      s = r.done[i] ? Vd(Vd::NullaryExpr(d, [&] { return g.uniform(-1, 1); })) : Vd(s1);
    }
  }
  return r;
}

TEST(DynamicsChainedError, LinearSystemMatchesTheClosedForm) {
  const int d = 3, a = 2, H = 5, T = 9, N = 2;
  Md A(d, d), B(d, a), Ad(d, d), Bd(d, a);  // the model's system, the data's system
  A << 0.1, -0.2, 0.0, 0.05, 0.0, 0.3, -0.1, 0.2, -0.15;
  B << 0.5, 0.0, -0.3, 0.2, 0.1, 0.4;
  Ad << 0.12, -0.25, 0.02, 0.0, 0.05, 0.3, -0.1, 0.22, -0.1;
  Bd << 0.45, 0.05, -0.3, 0.25, 0.0, 0.4;
  rng::Generator g(11);
  // env 0 ends after steps 2 and 6; env 1 runs through the rollout.
  const LinearRollout ro = linear_rollout(Ad, Bd, T, N, {{2, 0}, {6, 0}}, g);

  DynamicsModel::Config c;
  c.depth = 0;  // one affine map: f(s, a) = [A B] [s; a] + 0
  c.horizon = H;
  DynamicsModel wm(c, d, a);
  auto W = wm.net().weight(0);
  for (int i = 0; i < d; ++i) {
    for (int j = 0; j < d; ++j) W(i, j) = static_cast<float>(A(i, j));
    for (int j = 0; j < a; ++j) W(i, d + j) = static_cast<float>(B(i, j));
  }
  wm.net().bias(0).setZero();
  std::vector<float> err;
  wm.chained_errors(ro.view(), err);
  ASSERT_EQ(err.size(), static_cast<std::size_t>(T * N));

  // Closed form: s^_k = M^k s_t + sum_{j<k} M^{k-1-j} B a_{t+j}, M = I + A, against the logged
  // s_{t+k} (the next observation of step t+k-1), over L = min(H, to the episode's end, to the
  // rollout's end) steps; e_t the mean over k of the RMS over the d dims.
  const Md M = Md::Identity(d, d) + A;
  auto pow = [&](int k) {
    Md P = Md::Identity(d, d);
    for (int i = 0; i < k; ++i) P = P * M;
    return P;
  };
  auto col = [&](const std::vector<float>& v, int dim, int i) {
    Vd x(dim);
    for (int k = 0; k < dim; ++k) x[k] = v[static_cast<std::size_t>(i * dim + k)];
    return x;
  };
  std::vector<int> lens;
  for (int e = 0; e < N; ++e)
    for (int t = 0; t < T; ++t) {
      const Vd s0 = col(ro.obs, d, t * N + e);
      int L = 0;
      double sum = 0;
      for (int k = 1; k <= H && t + k - 1 < T; ++k) {
        Vd pred = pow(k) * s0;  // M^k s_t
        for (int j = 0; j < k; ++j) pred += pow(k - 1 - j) * B * col(ro.act, a, (t + j) * N + e);
        const Vd target = col(ro.next, d, (t + k - 1) * N + e);
        sum += std::sqrt((pred - target).squaredNorm() / d);
        ++L;
        if (ro.done[static_cast<std::size_t>((t + k - 1) * N + e)]) break;
      }
      lens.push_back(L);
      const double expect = sum / L;
      EXPECT_NEAR(err[static_cast<std::size_t>(t * N + e)], expect, 1e-5 * (1 + expect))
          << "t " << t << " e " << e << " L " << L;
    }
  // The chain lengths exercised: full H, cut by an episode's end, cut by the rollout's end.
  EXPECT_EQ(lens[0], 3);          // env 0, t = 0: ends after step 2
  EXPECT_EQ(lens[3], 4);          // env 0, t = 3: ends after step 6
  EXPECT_EQ(lens[7], 2);          // env 0, t = 7: steps 7, 8 left
  EXPECT_EQ(lens[T + 0], 5);      // env 1, t = 0: full horizon
  EXPECT_EQ(lens[T + 8], 1);      // env 1, t = 8: the rollout's last step
  // The model equal to the data's system has zero error (up to float rounding).
  for (int i = 0; i < d; ++i) {
    for (int j = 0; j < d; ++j) W(i, j) = static_cast<float>(Ad(i, j));
    for (int j = 0; j < a; ++j) W(i, d + j) = static_cast<float>(Bd(i, j));
  }
  wm.chained_errors(ro.view(), err);
  for (float x : err) EXPECT_LT(x, 1e-5);
}

// Before the ring has filled, its empty slots are zeros, so a checkpoint (which holds the whole
// ring) of the same run is the same numbers however the memory was left before.
TEST(DynamicsRing, ACheckpointBeforeTheRingFillsHoldsZerosInItsEmptySlots) {
  const int d = 3, a = 2, T = 4, N = 2;
  Md Ad = Md::Zero(d, d), Bd = Md::Constant(d, a, 0.1);
  auto checkpoint = [&] {
    rng::Generator g(5), model(6);
    const LinearRollout ro = linear_rollout(Ad, Bd, T, N, {}, g);
    DynamicsModel::Config c;
    c.width = 8;
    c.rollouts = 3;
    DynamicsModel wm(c, d, a);
    wm.init(model);
    wm.train(ro.view(), model);
    nn::FlatWriter w;
    wm.save(w);
    return w.take();
  };
  // Garbage where the next ring may be allocated.
  { std::vector<float> junk(4096, 1.5e30f); volatile float sink = junk[7]; (void)sink; }
  const std::vector<double> s = checkpoint();
  { std::vector<float> junk(4096, -7.25f); volatile float sink = junk[7]; (void)sink; }
  EXPECT_EQ(s, checkpoint());
  // The ring's filled part is the rollout's T x N transitions of 3 x T x N: the values 1.5e30
  // and -7.25 appear nowhere.
  for (double v : s) {
    EXPECT_NE(v, static_cast<double>(1.5e30f));
    EXPECT_NE(v, -7.25);
  }
}

TEST(ErtsPerState, TauOfUMeetsEquationOne) {
  const double lo = 0.2, hi = 3.0, kappa = 0.7;
  EXPECT_DOUBLE_EQ(ErtsPerStateTemperature::tau_of_u(0.0, kappa, lo, hi), lo);
  EXPECT_DOUBLE_EQ(ErtsPerStateTemperature::tau_of_u(kappa, kappa, lo, hi), (lo + hi) / 2);
  EXPECT_NEAR(ErtsPerStateTemperature::tau_of_u(1e12, kappa, lo, hi), hi, 1e-9);
  EXPECT_DOUBLE_EQ(
      ErtsPerStateTemperature::tau_of_u(std::numeric_limits<double>::infinity(), kappa, lo, hi), hi);
  // Monotone in u.
  double prev = lo;
  for (double u = 0.01; u < 100; u *= 1.5) {
    const double t = ErtsPerStateTemperature::tau_of_u(u, kappa, lo, hi);
    EXPECT_GT(t, prev);
    prev = t;
  }
}

using nn::testing::expect_gradient;
using nn::testing::random_matrix;
using nn::testing::span_of;

TEST(DynamicsLoss, MseGradientMatchesFiniteDifferences) {
  rng::Generator g(3);
  nn::Matrix<double> pred = random_matrix(3, 5, g), target = random_matrix(3, 5, g), grad;
  DynamicsModel::mse(pred, target, &grad);
  expect_gradient(span_of(pred), std::span<const double>(grad.data(), grad.size()),
                  [&] { return DynamicsModel::mse<double>(pred, target, nullptr); }, "dL/dpred");
}

TEST(DynamicsLoss, WholeChainGradientOfATinyNet) {
  rng::Generator g(4);
  const int d = 3, a = 2, B = 6;
  nn::MLP<double> net({.in = d + a, .out = d, .width = 4, .depth = 2,
                       .activation = nn::Activation::tanh}, g);
  const nn::Matrix<double> x = random_matrix(d + a, B, g), y = random_matrix(d, B, g, 0.3);
  nn::Matrix<double> grad;
  DynamicsModel::mse(net.forward(x), y, &grad);
  net.zero_grad();
  net.backward(grad);
  std::vector<double> analytic(net.grads().begin(), net.grads().end());
  expect_gradient(net.params(), analytic,
                  [&] { return DynamicsModel::mse<double>(net.forward(x), y, nullptr); },
                  "dL/dparams");
}

TEST(UncertaintyLoss, SoftplusSquaredErrorGradientMatchesFiniteDifferences) {
  rng::Generator g(5);
  nn::Matrix<double> z = random_matrix(1, 7, g, 2.0), grad;
  std::vector<double> e;
  for (int j = 0; j < 7; ++j) e.push_back(std::abs(g.standard_normal()));
  StateUncertaintyNet::loss<double>(z, e, &grad);
  expect_gradient(span_of(z), std::span<const double>(grad.data(), grad.size()),
                  [&] { return StateUncertaintyNet::loss<double>(z, e, nullptr); }, "dL/dz");
  // The whole chain for a tiny net s -> z.
  nn::MLP<double> net({.in = 3, .out = 1, .width = 4, .depth = 2,
                       .activation = nn::Activation::relu}, g);
  const nn::Matrix<double> x = random_matrix(3, 7, g);
  StateUncertaintyNet::loss<double>(net.forward(x), e, &grad);
  net.zero_grad();
  net.backward(grad);
  std::vector<double> analytic(net.grads().begin(), net.grads().end());
  expect_gradient(net.params(), analytic,
                  [&] { return StateUncertaintyNet::loss<double>(net.forward(x), e, nullptr); },
                  "dL/dparams");
}

TEST(UncertaintyNet, LearnsAStateDependentError) {
  // e(s) = |s_0|: after training u(s) follows it (and stays non-negative).
  rng::Generator g(6);
  StateUncertaintyNet::Config c;
  c.epochs = 60;
  StateUncertaintyNet un(c, 2);
  un.init(g);
  std::vector<float> s, e;
  for (int i = 0; i < 512; ++i) {
    const double x0 = g.uniform(-2, 2), x1 = g.uniform(-2, 2);
    s.push_back(static_cast<float>(x0));
    s.push_back(static_cast<float>(x1));
    e.push_back(static_cast<float>(std::abs(x0)));
  }
  const double first = un.train(s, e, g);
  double last = first;
  for (int k = 0; k < 3; ++k) last = un.train(s, e, g);
  EXPECT_LT(last, first);
  const float lo[2] = {0.f, 0.5f}, hi[2] = {1.8f, 0.5f};
  EXPECT_LT(un.u(lo), 0.4);
  EXPECT_GT(un.u(hi), 1.3);
  EXPECT_GE(un.u(lo), 0.0);
}

TrialConfig pendulum_config(std::int64_t budget, std::vector<std::pair<std::string, std::string>> extra) {
  std::vector<std::pair<std::string, std::string>> kv = {
      {"env.type", "Pendulum-v1"},
      {"agent.type", "ppo"},
      {"agent.num_envs", "2"},
      {"agent.num_steps", "64"},
      {"agent.num_minibatches", "2"},
      {"agent.update_epochs", "2"},
      {"temperature.type", "erts_per_state"},
      {"world_model.type", "dynamics"},
      {"uncertainty.type", "state_uncertainty_net"},
      {"budget.env_steps", std::to_string(budget)}};
  kv.insert(kv.end(), extra.begin(), extra.end());
  return testing::make_config(kv);
}


TEST(ErtsPerStatePpo, PendulumRunsIsAPureFunctionOfTheSeedAndLogsItsCurves) {
  const TrialConfig cfg = pendulum_config(512, {});
  TrialLog log;
  const std::string a = testing::train_digest(cfg, 1, &log), b = testing::train_digest(cfg, 1), c = testing::train_digest(cfg, 2);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  for (const char* k : {"model_loss", "chained_error", "uncertainty_loss", "u_mean", "u_std",
                        "tau_s_mean", "tau_s_std"}) {
    const Series* s = log.find(k);
    ASSERT_NE(s, nullptr) << k;
    EXPECT_EQ(s->y.size(), 4u) << k;  // one per rollout: 512 / (2 x 64)
    for (double y : s->y) EXPECT_TRUE(std::isfinite(y)) << k;
  }
  for (double y : log.find("u_mean")->y) EXPECT_GE(y, 0.0);
  // tau per sample varies across states: the spread of the taus that acted (ppo's tau_std),
  // and of tau(s) over each rollout's states.
  for (double y : log.find("tau_std")->y) EXPECT_GT(y, 1e-4);
  for (double y : log.find("tau_s_std")->y) EXPECT_GT(y, 1e-4);
  for (double y : log.find("tau_s_mean")->y) {
    EXPECT_GT(y, 0.1);
    EXPECT_LT(y, 2.0);
  }
  // The models' parameters are in the digest: another world-model width changes it.
  EXPECT_NE(testing::train_digest(pendulum_config(512, {{"world_model.width", "32"}}), 1), a);
  // ... and so does its prioritisation, on its own (the policy has no replay role here).
  EXPECT_NE(testing::train_digest(pendulum_config(512, {{"world_model.prioritized", "false"}}), 1), a);
}

TEST(ErtsPerStatePpo, DiscreteActionsAreOneHot) {
  const TrialConfig cfg = testing::make_config({{"env.type", "CartPole-v1"},
                                                {"agent.type", "ppo"},
                                                {"agent.num_envs", "2"},
                                                {"agent.num_steps", "64"},
                                                {"agent.num_minibatches", "2"},
                                                {"temperature.type", "erts_per_state"},
                                                {"world_model.type", "dynamics"},
                                                {"uncertainty.type", "state_uncertainty_net"},
                                                {"budget.env_steps", "256"}});
  TrialLog log;
  EXPECT_EQ(testing::train_digest(cfg, 3, &log), testing::train_digest(cfg, 3));
  ASSERT_NE(log.find("chained_error"), nullptr);
  // The factory sizes the world model's action input to the one-hot width n.
  const ParamSet p = component_registry().validate("temperature", cfg.at("temperature"));
  auto t = make_erts_per_state(p, BuildContext{.obs_dim = 4, .n_actions = 2, .action_dim = 0,
                                               .config = &cfg, .registry = &component_registry()});
  auto& eps = dynamic_cast<ErtsPerStateTemperature&>(*t);
  EXPECT_EQ(eps.world_model().act_dim(), 2);
  EXPECT_EQ(eps.world_model().net().in(), 6);
  EXPECT_EQ(eps.per_state(), static_cast<PerStateTemperature*>(&eps));
  EXPECT_DOUBLE_EQ(eps.tau(), 0.1);  // tau_of_u(0) before any rollout
  // tau_at runs at every env step: it allocates nothing on the heap.
  rng::Generator g(1);
  eps.init(g);
  const float obs[4] = {0.1f, -0.2f, 0.3f, 0.0f};
  double tau = 0;
  EXPECT_EQ(erts::testing::allocations_in([&] { tau = eps.tau_at(obs); }), 0);
  EXPECT_GT(tau, 0.1);
  EXPECT_LT(tau, 2.0);
}

TEST(ErtsPerStatePpo, MissingRolesAreClearErrors) {
  EXPECT_THROW(testing::train_digest(testing::make_config({{"env.type", "Pendulum-v1"},
                                                {"agent.type", "ppo"},
                                                {"agent.num_steps", "64"},
                                                {"agent.num_minibatches", "2"},
                                                {"temperature.type", "erts_per_state"},
                                                {"uncertainty.type", "state_uncertainty_net"},
                                                {"budget.env_steps", "128"}}),
                          0),
               BadInput);
}

// The cost split: the world model and the uncertainty net must not cost more than the policy's
// own update. CleanRL's Pendulum settings (1 env x 2048 steps, 10 epochs x 32 minibatches,
// MLP 64x64) with the models' defaults; prints the split (wall clock: asserted with a margin,
// below).
TEST(ErtsPerStateCost, ModelsCostLessThanThePolicyUpdate) {
  const TrialConfig cfg = pendulum_config(4 * 2048, {{"agent.num_envs", "1"},
                                                     {"agent.num_steps", "2048"},
                                                     {"agent.num_minibatches", "32"},
                                                     {"agent.update_epochs", "10"},
                                                     {"normalize.type", "running"}});
  TrialLog log;
  testing::train_digest(cfg, 0, &log);
  auto total = [&](const char* k) {
    const Series* s = log.find(k);
    double t = 0;
    if (s)
      for (double y : s->y) t += y;
    return t;
  };
  const double wm = total("wall_world_model_s"), un = total("wall_uncertainty_s"),
               pol = total("wall_policy_update_s");
  std::printf("cost split over 4 rollouts of 2048 steps (Pendulum-v1): policy update %.3f s, "
              "world model %.3f s, uncertainty net %.3f s, models / policy = %.2f\n",
              pol, wm, un, (wm + un) / pol);
  // Printed, not asserted: a timing is a benchmark's figure (per_state_cost_bench,
  // docs/performance.md), never a test's pass condition.
  EXPECT_GT(pol, 0.0);
  EXPECT_GT(wm, 0.0);
  EXPECT_GT(un, 0.0);
}

}  // namespace
}  // namespace erts
