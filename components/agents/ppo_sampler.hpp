// ppo's minibatch units, drawn from the rollout ring. A unit is one sample (mlp, conv torsos)
// or one env's whole rollout (lstm), named by (slot, unit). Uniform: each epoch one shuffled
// pass over the current rollout's units. Prioritized: units drawn with replacement from the
// filled rollouts by a sum tree over (|A| + eps)^alpha, each weighted (N P)^-beta / max, beta
// annealed from beta0 to 1 over the budget.
#pragma once
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "components/agents/ppo_rollout.hpp"
#include "components/replay/sum_tree.hpp"
#include "envs/rng/generator.hpp"

namespace erts::ppo {

using Unit = std::pair<int, int>;  // (slot, unit)

class UnitSampler {
 public:
  // The replay role under ppo: uniform (a replay that provides no kPrioritizedSampling), or
  // proportional to priorities with that replay's alpha, beta0 and eps (its parameters).
  struct Config {
    bool prioritized = false;
    double alpha = 0, beta0 = 0, eps = 0;
  };

  UnitSampler() : tree_(1) {}
  // K rollouts of T steps x N envs; recurrent: a unit is an env's whole rollout.
  UnitSampler(const Config& c, int K, int T, int N, bool recurrent);

  bool prioritized() const { return c_.prioritized; }
  int units_per_rollout() const { return units_per_; }
  // Prioritized: the priorities of the units of the rollout just stored in `slot`.
  void set_priorities(int slot, const Rollout& ro);
  // Before an update's epochs: the slot of the current rollout, how many rollouts are
  // filled, and the progress through the budget (beta's annealing).
  void begin_update(int slot, int filled, double progress);
  // Uniform: the epoch's shuffled pass over the current rollout's units.
  void begin_epoch(rng::Generator& mb_rng);
  // Minibatch b of units_mb units: units() and weights().
  void draw(int b, int units_mb, rng::Generator& replay_rng);
  const std::vector<Unit>& units() const { return mb_units_; }
  const std::vector<float>& weights() const { return unit_w_; }

  SumTree& tree() { return tree_; }

 private:
  Config c_;
  int T_ = 0, N_ = 0, units_per_ = 0;
  bool recurrent_ = false;
  SumTree tree_;
  int slot_ = 0, filled_ = 0;
  double beta_ = 0;
  std::vector<Unit> order_;  // uniform: the epoch's pass
  std::vector<Unit> mb_units_;
  std::vector<float> unit_w_;
};

}  // namespace erts::ppo
