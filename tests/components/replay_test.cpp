// Replay: the ring's wrap, uniform sampling, the sum-tree's sums and sampling distribution,
// prioritized replay's probabilities, importance weights and beta annealing.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <vector>

#include "components/registry.hpp"
#include "components/replay/prioritized.hpp"
#include "components/replay/sum_tree.hpp"
#include "components/replay/uniform.hpp"

namespace {
using namespace erts;

// Transition k: obs (k, -k), action k % 3, reward k / 10, next_obs (k + 1, -k - 1).
void add_k(Replay& r, int k) {
  std::array<float, 2> o{float(k), float(-k)}, n{float(k + 1), float(-k - 1)};
  r.add(o, k % 3, k / 10.0, n, k % 5 == 0);
}

TEST(Ring, WrapsAndOverwritesTheOldest) {
  UniformReplay r({.capacity = 4}, 2);
  for (int k = 0; k < 6; ++k) add_k(r, k);
  EXPECT_EQ(r.size(), 4);
  // slots hold 4, 5, 2, 3
  rng::Generator g(0);
  ReplayBatch b;
  std::map<int, int> seen;
  for (int s = 0; s < 200; ++s) {
    r.sample(8, g, b);
    for (int j = 0; j < 8; ++j) {
      const int k = static_cast<int>(b.obs(0, j));
      seen[k]++;
      EXPECT_EQ(b.obs(1, j), -k);
      EXPECT_EQ(b.next_obs(0, j), k + 1);
      EXPECT_EQ(b.action[j], k % 3);
      EXPECT_FLOAT_EQ(b.reward[j], float(k / 10.0));
      EXPECT_EQ(b.terminated[j], k % 5 == 0 ? 1.0f : 0.0f);
      EXPECT_EQ(b.weight[j], 1.0f);
      const std::int64_t slot = b.index[j];
      EXPECT_EQ(slot, k % 4);
    }
  }
  EXPECT_EQ(seen.size(), 4u);
  EXPECT_EQ(seen.count(0), 0u);
  EXPECT_EQ(seen.count(1), 0u);
  for (int k = 2; k < 6; ++k) EXPECT_NEAR(seen[k] / 1600.0, 0.25, 0.04) << k;
}

TEST(Ring, AddReturnsTheSlot) {
  UniformReplay r({.capacity = 3}, 2);
  std::array<float, 2> o{0, 0};
  std::vector<std::int64_t> slots;
  for (int k = 0; k < 7; ++k) slots.push_back(r.add(o, 0, 0, o, false));
  EXPECT_EQ(slots, (std::vector<std::int64_t>{0, 1, 2, 0, 1, 2, 0}));
}

TEST(Uniform, SameGeneratorSameBatch) {
  UniformReplay r({.capacity = 100}, 2);
  for (int k = 0; k < 50; ++k) add_k(r, k);
  rng::Generator g1(7), g2(7), g3(8);
  ReplayBatch a, b, c;
  r.sample(16, g1, a);
  r.sample(16, g2, b);
  r.sample(16, g3, c);
  EXPECT_EQ(a.index, b.index);
  EXPECT_NE(a.index, c.index);
}

TEST(SumTree, SumsAndUpdates) {
  SumTree t(5);  // not a power of two
  std::vector<double> v = {1, 2, 3, 4, 5};
  for (int i = 0; i < 5; ++i) t.set(i, v[i]);
  EXPECT_DOUBLE_EQ(t.total(), 15.0);
  t.set(2, 0.5);
  EXPECT_DOUBLE_EQ(t.total(), 12.5);
  EXPECT_DOUBLE_EQ(t.get(2), 0.5);
  // prefix boundaries: [0,1) -> 0, [1,3) -> 1, [3,3.5) -> 2, [3.5,7.5) -> 3, [7.5,12.5) -> 4
  EXPECT_EQ(t.find(0.0), 0);
  EXPECT_EQ(t.find(0.999), 0);
  EXPECT_EQ(t.find(1.0), 1);
  EXPECT_EQ(t.find(2.999), 1);
  EXPECT_EQ(t.find(3.0), 2);
  EXPECT_EQ(t.find(3.49), 2);
  EXPECT_EQ(t.find(3.5), 3);
  EXPECT_EQ(t.find(7.5), 4);
  EXPECT_EQ(t.find(12.5), 4);   // at the total: the last positive leaf
  EXPECT_EQ(t.find(100.0), 4);
  t.set(4, 0.0);
  EXPECT_EQ(t.find(12.0), 3);   // never a zero leaf
  EXPECT_THROW(t.set(5, 1.0), std::out_of_range);
  EXPECT_THROW(t.set(0, -1.0), std::invalid_argument);
}

TEST(SumTree, SamplingDistributionIsProportional) {
  SumTree t(4);
  const std::vector<double> v = {1, 0, 3, 6};
  for (int i = 0; i < 4; ++i) t.set(i, v[i]);
  rng::Generator g(1);
  std::vector<int> count(4, 0);
  const int n = 100000;
  for (int s = 0; s < n; ++s) count[t.find(g.random() * t.total())]++;
  EXPECT_EQ(count[1], 0);
  for (int i : {0, 2, 3}) EXPECT_NEAR(count[i] / double(n), v[i] / 10.0, 0.005) << i;
}

TEST(Prioritized, NewTransitionsAtMaxPriority) {
  PrioritizedReplay r({.capacity = 8, .alpha = 0.6, .beta0 = 0.4, .eps = 1e-6}, 2);
  add_k(r, 0);
  add_k(r, 1);
  EXPECT_DOUBLE_EQ(r.tree().get(0), 1.0);  // max priority 1 at the start
  std::vector<std::int64_t> idx = {0, 1};
  std::vector<double> td = {3.0, 0.5};
  r.update_priorities(idx, td);
  EXPECT_DOUBLE_EQ(r.max_priority(), 3.0 + 1e-6);
  EXPECT_DOUBLE_EQ(r.tree().get(0), std::pow(3.0 + 1e-6, 0.6));
  EXPECT_DOUBLE_EQ(r.tree().get(1), std::pow(0.5 + 1e-6, 0.6));
  add_k(r, 2);
  EXPECT_DOUBLE_EQ(r.tree().get(2), std::pow(3.0 + 1e-6, 0.6));
  // negative TD errors count by magnitude
  std::vector<std::int64_t> i1 = {1};
  std::vector<double> t1 = {-2.0};
  r.update_priorities(i1, t1);
  EXPECT_DOUBLE_EQ(r.tree().get(1), std::pow(2.0 + 1e-6, 0.6));
}

TEST(Prioritized, SamplingFollowsPriorityAndWeightsCorrectIt) {
  const double alpha = 0.6;
  PrioritizedReplay r({.capacity = 4, .alpha = alpha, .beta0 = 0.4, .eps = 1e-6}, 2);
  for (int k = 0; k < 4; ++k) add_k(r, k);
  std::vector<std::int64_t> idx = {0, 1, 2, 3};
  std::vector<double> td = {0.0, 1.0, 2.0, 4.0};
  r.update_priorities(idx, td);
  std::vector<double> pa(4);
  double sum = 0;
  for (int i = 0; i < 4; ++i) sum += pa[i] = std::pow(td[i] + 1e-6, alpha);
  rng::Generator g(3);
  ReplayBatch b;
  std::vector<int> count(4, 0);
  const int rounds = 20000, batch = 8;
  for (int s = 0; s < rounds; ++s) {
    r.sample(batch, g, b);
    float maxw = 0;
    for (int j = 0; j < batch; ++j) {
      const auto i = b.index[j];
      count[i]++;
      EXPECT_EQ(static_cast<int>(b.obs(0, j)), i);  // the stored transition of that slot
      maxw = std::max(maxw, b.weight[j]);
    }
    EXPECT_FLOAT_EQ(maxw, 1.0f);  // normalised by the batch max
    // w_j / w_k = (P_k / P_j)^beta
    for (int j = 1; j < batch; ++j)
      EXPECT_NEAR(b.weight[j] / b.weight[0],
                  std::pow(pa[b.index[0]] / pa[b.index[j]], 0.4), 1e-5);
  }
  for (int i = 1; i < 4; ++i)
    EXPECT_NEAR(count[i] / double(rounds * batch), pa[i] / sum, 0.01) << i;
  EXPECT_LT(count[0], rounds * batch / 1000);  // priority 1e-6^0.6: practically never
}

TEST(Prioritized, BetaAnnealsLinearlyToOne) {
  PrioritizedReplay r({.capacity = 4, .alpha = 0.6, .beta0 = 0.4, .eps = 1e-6}, 2);
  EXPECT_DOUBLE_EQ(r.beta(), 0.4);
  r.set_progress(0.5);
  EXPECT_DOUBLE_EQ(r.beta(), 0.7);
  r.set_progress(1.0);
  EXPECT_DOUBLE_EQ(r.beta(), 1.0);
  r.set_progress(2.0);
  EXPECT_DOUBLE_EQ(r.beta(), 1.0);
  // at beta = 1 the weights undo the sampling bias exactly: w ~ 1 / P
  for (int k = 0; k < 4; ++k) add_k(r, k);
  std::vector<std::int64_t> idx = {0, 1, 2, 3};
  std::vector<double> td = {1.0, 2.0, 3.0, 4.0};
  r.update_priorities(idx, td);
  rng::Generator g(5);
  ReplayBatch b;
  r.sample(4, g, b);
  for (int j = 0; j < 4; ++j)
    for (int k = 0; k < 4; ++k)
      EXPECT_NEAR(b.weight[j] / b.weight[k],
                  r.tree().get(b.index[k]) / r.tree().get(b.index[j]), 1e-5);
}

TEST(Registry, ReplaysAreRegistered) {
  const auto& reg = component_registry();
  ComponentConfig c;
  c.type = "prioritized";
  BuildContext ctx;
  ctx.obs_dim = 3;
  auto r = reg.make<Replay>("replay", c, ctx);
  EXPECT_EQ(r->capacity(), 10000);
  c.type = "uniform";
  c.params["capacity"] = {"0", "m.yaml:1:1"};
  EXPECT_THROW(reg.make<Replay>("replay", c, ctx), BadInput);
}

}  // namespace
