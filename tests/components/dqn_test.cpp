// dqn: one update on a hand-made batch (Huber gradient against finite differences, targets,
// terminal masking, the td_error and relative_td_error signals, importance weights and priorities, clipping), the
// target update, action selection, and whole training runs on CartPole through a test
// TrialContext (budget, curves, determinism, paired initial networks, no per-step allocation).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "components/agents/boltzmann.hpp"
#include "components/agents/dqn.hpp"
#include "components/torso/mlp_torso.hpp"
#include "components/replay/prioritized.hpp"
#include "components/replay/uniform.hpp"
#include "components/temperature/erts.hpp"
#include "components/temperature/fixed.hpp"
#include "dqn_test_context.hpp"

#include "tests/common/alloc_counter.hpp"

namespace {
using namespace erts;
using erts::testing::cartpole_dqn;
using erts::testing::TestContext;

constexpr int kObs = 3, kAct = 2, kB = 6;

DqnAgent::Config small_config() {
  DqnAgent::Config c;
  c.batch = kB;
  c.max_grad_norm = 1e9;  // no clipping unless a test asks
  return c;
}

MlpTorso small_torso() {
  MlpTorso t;
  t.config.width = 8;
  t.config.depth = 1;
  t.config.activation = nn::Activation::tanh;  // smooth: finite differences are clean
  return t;
}

// torso mlp's Q-network for kObs observations and kAct actions, and its one MLP.
std::unique_ptr<FeedForwardNet> q_net(rng::Generator& init) {
  return small_torso().feedforward(
      {.obs_shape = {kObs}, .heads = {{.out = kAct, .gain = 1.0}}, .where = "torso"}, init);
}
nn::MLP<float>& mlp(FeedForwardNet& net) { return dynamic_cast<MlpNet&>(net).network(0); }

// window 1: signal() is the last observation
std::unique_ptr<Temperature> erts_w1() {
  ErtsTemperature::Config c;
  c.window = 1;
  return std::make_unique<ErtsTemperature>(c);
}

ReplayBatch hand_batch() {
  ReplayBatch b;
  b.resize(kObs, kB);
  rng::Generator g(42);
  for (int j = 0; j < kB; ++j)
    for (int k = 0; k < kObs; ++k) {
      b.obs(k, j) = static_cast<float>(g.uniform(-1, 1));
      b.next_obs(k, j) = static_cast<float>(g.uniform(-1, 1));
    }
  // rewards chosen so that both Huber regimes occur (|td| well below and well above 1)
  const float rewards[kB] = {0.1f, 3.0f, -2.5f, 0.2f, 4.0f, -0.1f};
  for (int j = 0; j < kB; ++j) {
    const auto u = static_cast<std::size_t>(j);
    b.action[u] = j % kAct;
    b.reward[u] = rewards[j];
    b.terminated[u] = (j == 1 || j == 4) ? 1.0f : 0.0f;
    b.weight[u] = 1.0f;
    b.index[u] = j;
  }
  return b;
}

// The loss dqn minimises, recomputed from scratch in double: mean_j w_j Huber(Q(s_j, a_j) - y_j).
struct Reference {
  std::vector<double> td, y;
  double loss = 0;
};
Reference reference(nn::MLP<float> q, nn::MLP<float> target, const ReplayBatch& b, double gamma,
                    double delta) {
  Reference r;
  for (int j = 0; j < kB; ++j) {
    const auto u = static_cast<std::size_t>(j);
    std::vector<float> s(kObs), s2(kObs);
    for (int k = 0; k < kObs; ++k) s[k] = b.obs(k, j), s2[k] = b.next_obs(k, j);
    const auto& qn = target.forward_single(std::span<const float>(s2));
    const double y = b.reward[u] + gamma * (1.0 - b.terminated[u]) * qn.maxCoeff();
    const auto& qs = q.forward_single(std::span<const float>(s));
    const double td = qs[b.action[u]] - y;
    r.td.push_back(td);
    r.y.push_back(y);
    const double a = std::abs(td);
    r.loss += b.weight[u] * (a <= delta ? 0.5 * td * td : delta * (a - 0.5 * delta)) / kB;
  }
  return r;
}

TEST(DqnUpdate, LossSignalAndHuberGradientMatchFiniteDifferences) {
  DqnAgent agent(small_config());
  rng::Generator init(1);
  agent.build(q_net(init),
              std::make_unique<UniformReplay>(UniformReplay::Config{.capacity = 10}, kObs),
              erts_w1());
  // a target that differs from the online net, so the test sees which one is used where
  rng::Generator init2(2);
  nn::MLP<float> other(small_torso().network(kObs, kAct), init2);
  mlp(agent.target_network()).copy_params_from(other);

  const ReplayBatch b = hand_batch();
  const nn::MLP<float> q0 = mlp(agent.q_network());
  const nn::MLP<float> t0 = mlp(agent.target_network());
  const Reference ref = reference(q0, t0, b, 0.99, 1.0);
  int inside = 0, outside = 0;
  for (double td : ref.td) (std::abs(td) < 0.8 ? inside : outside) += std::abs(td) > 1.2 || std::abs(td) < 0.8;
  ASSERT_GT(inside, 0);
  ASSERT_GT(outside, 0);

  const DqnAgent::UpdateStats s = agent.update(b);
  EXPECT_NEAR(s.loss, ref.loss, 1e-5);
  double mean_abs = 0;
  for (double td : ref.td) mean_abs += std::abs(td) / kB;
  EXPECT_NEAR(s.mean_abs_td, mean_abs, 1e-5);
  // the temperature saw the mean raw |TD error| of this batch
  EXPECT_DOUBLE_EQ(agent.temperature().signal(), s.mean_abs_td);
  // the parameters moved (Adam stepped) but the target did not
  EXPECT_NE(std::vector<float>(mlp(agent.q_network()).params().begin(), mlp(agent.q_network()).params().end()),
            std::vector<float>(q0.params().begin(), q0.params().end()));
  EXPECT_EQ(std::vector<float>(mlp(agent.target_network()).params().begin(),
                               mlp(agent.target_network()).params().end()),
            std::vector<float>(t0.params().begin(), t0.params().end()));

  // grads() still holds dL/dtheta at the pre-step parameters: central differences
  const auto grads = mlp(agent.q_network()).grads();
  const double h = 1e-3;
  double gnorm2 = 0;
  for (std::size_t i = 0; i < grads.size(); ++i) {
    nn::MLP<float> qp = q0, qm = q0;
    qp.params()[i] += static_cast<float>(h);
    qm.params()[i] -= static_cast<float>(h);
    const double hp = static_cast<double>(qp.params()[i]) - q0.params()[i];
    const double hm = q0.params()[i] - static_cast<double>(qm.params()[i]);
    const double fd = (reference(qp, t0, b, 0.99, 1.0).loss - reference(qm, t0, b, 0.99, 1.0).loss) /
                      (hp + hm);
    EXPECT_NEAR(grads[i], fd, 2e-3 + 1e-2 * std::abs(fd)) << "parameter " << i;
    gnorm2 += static_cast<double>(grads[i]) * grads[i];
  }
  EXPECT_NEAR(s.grad_norm, std::sqrt(gnorm2), 1e-5);
}

// relative_td_error: the batch's mean |TD error| over its mean |TD target|, both before the
// optimiser step, seen by a temperature driven by it; and free of the return's scale: with
// the rewards and both networks' outputs 10 times larger, td_error is 10 times larger and
// relative_td_error the same.
TEST(DqnUpdate, RelativeTdErrorIsTheMeanAbsTdOverTheMeanAbsTarget) {
  auto make = [](Signal signal) {
    ErtsTemperature::Config tc;
    tc.window = 1;
    tc.signal = signal;
    auto agent = std::make_unique<DqnAgent>(small_config());
    rng::Generator init(1);
    agent->build(q_net(init),
                 std::make_unique<UniformReplay>(UniformReplay::Config{.capacity = 10}, kObs),
                 std::make_unique<ErtsTemperature>(tc));
    return agent;
  };
  const ReplayBatch b = hand_batch();
  auto agent = make(Signal::relative_td_error);
  const Reference ref = reference(mlp(agent->q_network()), mlp(agent->target_network()), b, 0.99, 1.0);
  double abs_td = 0, abs_y = 0;
  for (int j = 0; j < kB; ++j) abs_td += std::abs(ref.td[j]), abs_y += std::abs(ref.y[j]);
  ASSERT_GT(abs_y, 1.0);  // the hand batch's rewards keep the targets away from 0
  agent->update(b);
  const double relative = agent->temperature().signal();
  EXPECT_NEAR(relative, abs_td / abs_y, 1e-6);

  ReplayBatch b10 = b;
  for (float& r : b10.reward) r *= 10.0f;
  for (Signal signal : {Signal::relative_td_error, Signal::td_error}) {
    auto scaled = make(signal);
    for (nn::MLP<float>* net : {&mlp(scaled->q_network()), &mlp(scaled->target_network())}) {
      const nn::Index last = net->num_layers() - 1;
      net->weight(last) *= 10.0f;
      net->bias(last) *= 10.0f;
    }
    scaled->update(b10);
    if (signal == Signal::relative_td_error)
      EXPECT_NEAR(scaled->temperature().signal(), relative, 1e-5 * relative);
    else
      EXPECT_NEAR(scaled->temperature().signal(), 10 * abs_td / kB, 1e-4 * abs_td);
  }
}

// The target-value cache (a transition's max_a' Q_target(s', a') kept until the target
// network or the slot changes) gives exactly the bits of recomputing it every update: agent A
// samples from its replay (cached), agent B gets the same batches marked as hand-made
// (uncached). The ring is small, so slots are overwritten while cached; target updates and a
// direct write to the target network come in between.
TEST(DqnUpdate, TargetValueCacheGivesTheUncachedBits) {
  auto make = [] {
    auto agent = std::make_unique<DqnAgent>(small_config());
    rng::Generator init(3);
    agent->build(q_net(init),
                 std::make_unique<UniformReplay>(UniformReplay::Config{.capacity = 9}, kObs),
                 erts_w1());
    return agent;
  };
  const auto a = make(), b = make();
  rng::Generator data(8), sampler(4);
  std::vector<float> s(kObs), s2(kObs);
  ReplayBatch batch;
  for (int step = 0; step < 300; ++step) {
    for (int k = 0; k < kObs; ++k)
      s[static_cast<std::size_t>(k)] = static_cast<float>(data.uniform(-1, 1)),
      s2[static_cast<std::size_t>(k)] = static_cast<float>(data.uniform(-1, 1));
    a->replay().add(s, step % kAct, data.uniform(-1, 1), s2, step % 11 == 0);
    if (a->replay().size() < kB) continue;
    a->replay().sample(kB, sampler, batch);
    ASSERT_EQ(batch.source, &a->replay());
    ReplayBatch by_hand = batch;
    by_hand.source = nullptr;
    const auto sa = a->update(batch);
    const auto sb = b->update(by_hand);
    ASSERT_EQ(sa.loss, sb.loss) << "step " << step;
    if (step % 17 == 0) a->update_target(), b->update_target();
    if (step == 150) {  // a write through target_network() drops the cache too
      rng::Generator other(77);
      const nn::MLP<float> t(small_torso().network(kObs, kAct), other);
      mlp(a->target_network()).copy_params_from(t);
      mlp(b->target_network()).copy_params_from(t);
    }
  }
  const auto pa = a->parameters(), pb = b->parameters();
  ASSERT_EQ(pa.size(), pb.size());
  EXPECT_EQ(std::memcmp(pa.data(), pb.data(), pa.size() * sizeof(double)), 0);
  // and the cache was used: far fewer target forwards than B's one per sampled transition
  EXPECT_EQ(b->target_columns(), 295 * kB);
  EXPECT_LT(a->target_columns(), b->target_columns() / 2);
  std::printf("target columns: cached %lld, uncached %lld\n",
              static_cast<long long>(a->target_columns()),
              static_cast<long long>(b->target_columns()));
}

TEST(DqnUpdate, TerminalTransitionsDoNotBootstrap) {
  DqnAgent agent(small_config());
  rng::Generator init(3);
  agent.build(q_net(init),
              std::make_unique<UniformReplay>(UniformReplay::Config{.capacity = 10}, kObs),
              erts_w1());
  ReplayBatch b = hand_batch();
  for (auto& t : b.terminated) t = 1.0f;
  // with every transition terminal, next_obs cannot matter
  ReplayBatch b2 = b;
  b2.next_obs.setConstant(100.0f);
  DqnAgent agent2(small_config());
  rng::Generator init_b(3);
  agent2.build(q_net(init_b),
               std::make_unique<UniformReplay>(UniformReplay::Config{.capacity = 10}, kObs),
               erts_w1());
  const auto s1 = agent.update(b);
  const auto s2 = agent2.update(b2);
  EXPECT_EQ(s1.loss, s2.loss);
  EXPECT_EQ(s1.mean_abs_td, s2.mean_abs_td);
  // and the TD error is Q(s, a) - r
  nn::MLP<float> q(small_torso().network(kObs, kAct), *std::make_unique<rng::Generator>(3));
  double mean_abs = 0;
  for (int j = 0; j < kB; ++j) {
    std::vector<float> s(kObs);
    for (int k = 0; k < kObs; ++k) s[k] = b.obs(k, j);
    mean_abs += std::abs(q.forward_single(std::span<const float>(s))[b.action[j]] - b.reward[j]) / kB;
  }
  EXPECT_NEAR(s1.mean_abs_td, mean_abs, 1e-5);
}

TEST(DqnUpdate, ImportanceWeightsScaleTheLossAndPrioritiesFollowTd) {
  auto make = [](std::unique_ptr<Replay> r) {
    auto a = std::make_unique<DqnAgent>(small_config());
    rng::Generator init(5);
    a->build(q_net(init), std::move(r), erts_w1());
    return a;
  };
  auto per = std::make_unique<PrioritizedReplay>(PrioritizedReplay::Config{.capacity = 8}, kObs);
  PrioritizedReplay* per_raw = per.get();
  std::vector<float> o(kObs, 0.f);
  for (int k = 0; k < kB; ++k) per->add(o, 0, 0, o, false);
  auto a1 = make(std::move(per));
  auto a2 = make(std::make_unique<UniformReplay>(UniformReplay::Config{.capacity = 8}, kObs));
  ReplayBatch b = hand_batch(), half = hand_batch();
  for (auto& w : half.weight) w = 0.5f;
  const auto s_half = a1->update(half);
  const auto s_full = a2->update(b);
  EXPECT_NEAR(s_half.loss, 0.5 * s_full.loss, 1e-6);
  // the signal is the raw |TD|, not weighted
  EXPECT_DOUBLE_EQ(s_half.mean_abs_td, s_full.mean_abs_td);
  // priorities = (|td| + eps)^alpha at the sampled slots
  const Reference ref = [&] {
    DqnAgent fresh(small_config());
    rng::Generator init(5);
    fresh.build(q_net(init),
                std::make_unique<UniformReplay>(UniformReplay::Config{.capacity = 8}, kObs),
                erts_w1());
    return reference(mlp(fresh.q_network()), mlp(fresh.target_network()), b, 0.99, 1.0);
  }();
  for (int j = 0; j < kB; ++j)
    EXPECT_NEAR(per_raw->tree().get(j), std::pow(std::abs(ref.td[j]) + 1e-6, 0.6), 1e-5) << j;
}

TEST(DqnUpdate, GradientNormIsClipped) {
  DqnAgent::Config c = small_config();
  c.max_grad_norm = 0.01;
  DqnAgent agent(c);
  rng::Generator init(1);
  agent.build(q_net(init),
              std::make_unique<UniformReplay>(UniformReplay::Config{.capacity = 10}, kObs),
              erts_w1());
  const auto s = agent.update(hand_batch());
  ASSERT_GT(s.grad_norm, 0.01);
  double n2 = 0;
  for (float g : mlp(agent.q_network()).grads()) n2 += static_cast<double>(g) * g;
  EXPECT_NEAR(std::sqrt(n2), 0.01, 1e-6);
}

TEST(DqnUpdate, NonFiniteLossIsATrialFailure) {
  DqnAgent agent(small_config());
  rng::Generator init(1);
  agent.build(q_net(init),
              std::make_unique<UniformReplay>(UniformReplay::Config{.capacity = 10}, kObs),
              erts_w1());
  ReplayBatch b = hand_batch();
  b.reward[2] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(agent.update(b), TrialFailure);
  b.reward[2] = std::numeric_limits<float>::infinity();
  EXPECT_THROW(agent.update(b), TrialFailure);
}

TEST(DqnTarget, HardCopyAndPolyak) {
  for (double rho : {0.0, 0.25}) {
    DqnAgent::Config c = small_config();
    c.tau_polyak = rho;
    DqnAgent agent(c);
    rng::Generator init(1);
    agent.build(q_net(init),
                std::make_unique<UniformReplay>(UniformReplay::Config{.capacity = 10}, kObs),
                erts_w1());
    // the target starts as a copy
    EXPECT_TRUE(std::equal(mlp(agent.q_network()).params().begin(), mlp(agent.q_network()).params().end(),
                           mlp(agent.target_network()).params().begin()));
    const nn::MLP<float> before = mlp(agent.target_network());
    agent.update(hand_batch());
    agent.update_target();
    const auto q = mlp(agent.q_network()).params();
    const auto t = mlp(agent.target_network()).params();
    for (std::size_t i = 0; i < q.size(); ++i) {
      const float want = rho == 0.0 ? q[i]
                                    : static_cast<float>((1 - rho) * before.params()[i] + rho * q[i]);
      EXPECT_NEAR(t[i], want, 1e-6) << i;
    }
  }
}

TEST(Boltzmann, SamplesSoftmaxOfQOverTau) {
  nn::Vector<float> q(3);
  q << 1.0f, 2.0f, 0.5f;
  EXPECT_EQ(argmax(q), 1);
  for (double tau : {0.5, 2.0}) {
    rng::Generator g(9);
    std::vector<int> n(3, 0);
    const int N = 200000;
    for (int i = 0; i < N; ++i) n[sample_boltzmann(q, tau, g)]++;
    double z = 0;
    for (int i = 0; i < 3; ++i) z += std::exp(q[i] / tau);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(n[i] / double(N), std::exp(q[i] / tau) / z, 0.004);
  }
  // tiny tau: greedy; huge Q: no overflow
  rng::Generator g(1);
  nn::Vector<float> big(2);
  big << 1000.0f, 1001.0f;
  for (int i = 0; i < 100; ++i) EXPECT_EQ(sample_boltzmann(big, 1e-3, g), 1);
  nn::Vector<float> tie(3);
  tie << 1.0f, 3.0f, 3.0f;
  EXPECT_EQ(argmax(tie), 1);  // first maximum, as numpy
}

// --- whole trials on CartPole ---

TEST(DqnTrain, RunsTheBudgetAndLogsTheCurves) {
  TestContext ctx(cartpole_dqn(2000), 0, 2000);
  auto agent = component_registry().make<Agent>("agent", ctx.config().at("agent"), {});
  agent->train(ctx);
  ASSERT_EQ(ctx.calls().size(), 2000u);
  EXPECT_EQ(ctx.calls().front(), 1);
  EXPECT_EQ(ctx.calls().back(), 2000);
  const TrialLog& log = ctx.log();
  const Series* ret = log.find("return");
  ASSERT_NE(ret, nullptr);
  ASSERT_FALSE(ret->empty());
  EXPECT_EQ(log.find("true_return")->y, ret->y);  // CartPole has no shaping
  EXPECT_EQ(log.find("length")->y, ret->y);       // reward 1 per step
  double steps = 0;
  for (double l : log.find("length")->y) steps += l;
  EXPECT_LE(steps, 2000);
  EXPECT_EQ(log.find("length")->x.back(), steps);  // x = env steps at the episode's end
  EXPECT_EQ(log.find("tau")->x, (std::vector<double>{500, 1000, 1500, 2000}));
  EXPECT_EQ(log.find("tau")->y, (std::vector<double>{1, 1, 1, 1}));
  EXPECT_TRUE(log.find("signal")->empty());  // fixed tau has no signal
  EXPECT_EQ(log.find("loss")->x, (std::vector<double>{500, 1000, 1500, 2000}));
  EXPECT_EQ(agent->parameters().size(), 4u * 64 + 64 + 64 * 64 + 64 + 64 * 2 + 2);
}

// Trains erts (kappa, the default tau range [0.1, 2.0]) on CartPole for 2,000 env steps with
// the `extra` settings: its logged tau is Eq. 1 of its logged signal, which lies in (0, below).
void expect_erts_curves(std::vector<std::pair<std::string, std::string>> extra, double kappa,
                        double below) {
  extra.insert(extra.begin(), {{"temperature.type", "erts"}, {"temperature.kappa", format_double(kappa)}});
  TestContext ctx(cartpole_dqn(2000, extra), 0, 2000);
  auto agent = component_registry().make<Agent>("agent", ctx.config().at("agent"), {});
  agent->train(ctx);
  const Series* sig = ctx.log().find("signal");
  const Series* tau = ctx.log().find("tau");
  ASSERT_EQ(sig->x, (std::vector<double>{500, 1000, 1500, 2000}));
  for (std::size_t i = 0; i < sig->y.size(); ++i) {
    EXPECT_GT(sig->y[i], 0);
    EXPECT_LT(sig->y[i], below);
    EXPECT_DOUBLE_EQ(tau->y[i], ErtsTemperature::eq1(sig->y[i], kappa, 0.1, 2.0));
  }
}

TEST(DqnTrain, ErtsAndAnnealCurves) {
  expect_erts_curves({}, 2.0, std::numeric_limits<double>::infinity());
  // the anneal's final point is the paper's 0.195 at budget 10,000; at budget 2000:
  // progress (2000 - 500) / 2000
  TestContext ctx2(cartpole_dqn(2000, {{"temperature.type", "linear_anneal"}}), 0, 2000);
  auto a2 = component_registry().make<Agent>("agent", ctx2.config().at("agent"), {});
  a2->train(ctx2);
  EXPECT_NEAR(ctx2.log().find("tau")->y.back(), 0.25 * 2.0 + 0.75 * 0.1, 1e-12);
}

std::vector<double> run(const TrialConfig& c, std::uint64_t seed, std::int64_t budget,
                        TrialLog* log = nullptr) {
  TestContext ctx(c, seed, budget);
  auto agent = component_registry().make<Agent>("agent", c.at("agent"), {});
  agent->train(ctx);
  if (log) *log = ctx.log();
  return agent->parameters();
}

// A Box env reaching dqn's train (the loader refuses that manifest first; the Python module's
// trials do not pass through it) fails as bad input naming the env's place.
TEST(DqnTrain, ABoxEnvIsRefusedNamingTheEnvsPlace) {
  TrialConfig c = cartpole_dqn(100, {{"env.type", "Pendulum-v1"}});
  c["env"].where = "study.yaml:3:9";
  TestContext ctx(c, 0, 100);
  auto agent = component_registry().make<Agent>("agent", c.at("agent"), {});
  try {
    agent->train(ctx);
    FAIL() << "dqn trained on a Box action space";
  } catch (const BadInput& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("study.yaml:3:9: agent dqn needs a Discrete action space", 0), 0u) << what;
    EXPECT_NE(what.find("Pendulum-v1 has a Box one"), std::string::npos) << what;
  }
}

TEST(DqnTrain, DeterministicAndSeedsDiffer) {
  TrialLog l1, l2, l3;
  const auto p1 = run(cartpole_dqn(1500), 7, 1500, &l1);
  const auto p2 = run(cartpole_dqn(1500), 7, 1500, &l2);
  const auto p3 = run(cartpole_dqn(1500), 8, 1500, &l3);
  EXPECT_EQ(p1, p2);
  EXPECT_EQ(trial_digest(l1, p1), trial_digest(l2, p2));
  EXPECT_NE(p1, p3);
}

TEST(DqnTrain, VariantsOfASeedShareTheInitialNetworkAndStarts) {
  // budget below learning_starts: no update, so the parameters are the initial network
  const auto a = run(cartpole_dqn(300), 3, 300);
  const auto b = run(cartpole_dqn(300, {{"temperature.type", "erts"}, {"temperature.kappa", "0.5"},
                                        {"agent.lr", "3e-4"}, {"torso.activation", "relu"}}),
                     3, 300);
  EXPECT_EQ(a, b);
  // the same random-action phase: identical episodes
  TrialLog la, lb;
  run(cartpole_dqn(400), 4, 400, &la);
  run(cartpole_dqn(400, {{"temperature.type", "vdbe_softmax"}}), 4, 400, &lb);
  EXPECT_EQ(la.find("return")->y, lb.find("return")->y);
  EXPECT_NE(a, run(cartpole_dqn(300), 4, 300));
}

TEST(DqnTrain, NoHeapAllocationPerStep) {
  TestContext ctx(cartpole_dqn(4000, {{"replay.type", "prioritized"}}), 0, 4000);
  long at1000 = 0, at4000 = 0;
  ctx.hook = [&](std::int64_t t) {
    if (t == 1000) at1000 = erts::testing::heap_allocations();
    if (t == 4000) at4000 = erts::testing::heap_allocations();
  };
  auto agent = component_registry().make<Agent>("agent", ctx.config().at("agent"), {});
  agent->train(ctx);
  // only the curves grow (amortised, a few reallocations); one per step would be >= 3000
  EXPECT_LT(at4000 - at1000, 60) << "allocations between steps 1000 and 4000";
}

TEST(DqnTrain, ProvidesTdErrorAndRelativeTdError) {
  const auto& info = component_registry().info("agent", "dqn");
  ComponentConfig c;
  c.type = "dqn";
  EXPECT_EQ(info.provides(component_registry().validate("agent", c)),
            (std::vector<std::string>{"td_error", "relative_td_error"}));
}

// erts driven by relative_td_error trains through a trial configuration and logs the ratio
// (CartPole's targets grow towards 1 / (1 - gamma) = 100, so the ratio is well below 1).
TEST(DqnTrain, ErtsDrivenByTheRelativeTdError) {
  expect_erts_curves({{"temperature.signal", "relative_td_error"}}, 0.05, 1.0);
}

// Env steps per second with training every step (batch 64, 64x64 MLP), one core. Not a
// pass/fail check: run with --gtest_also_run_disabled_tests --gtest_filter=*Throughput*.
TEST(DqnTrain, DISABLED_Throughput) {
  for (const char* replay : {"uniform", "prioritized"}) {
    const std::int64_t budget = 20000;
    TestContext ctx(cartpole_dqn(budget, {{"replay.type", replay}}), 0, budget);
    auto agent = component_registry().make<Agent>("agent", ctx.config().at("agent"), {});
    const auto t0 = std::chrono::steady_clock::now();
    agent->train(ctx);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("dqn %s replay: %lld env steps in %.3f s = %.0f steps/s\n", replay,
                static_cast<long long>(budget), s, budget / s);
  }
}

}  // namespace
