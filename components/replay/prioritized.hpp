// `prioritized`: proportional prioritized experience replay (Schaul et al. 2016, Sec. 3.3 and
// Algorithm 1), on a sum-tree:
//  - P(i) = p_i^alpha / sum_k p_k^alpha, with p_i = |TD error_i| + eps after each update;
//  - a new transition enters at the largest priority seen so far (1 at the start), so it is
//    replayed at least once soon;
//  - a batch of B is drawn stratified: one mass uniform in each of B equal segments of the
//    total (Schaul's Appendix B.2.1; OpenAI baselines' _sample_proportional);
//  - importance weights w_i = (N P(i))^-beta / max_j w_j, the max over the batch (Algorithm 1
//    line 10), N the number stored; beta = beta0 + (1 - beta0) * progress, annealed linearly
//    to 1 over the budget (the agent sets progress = t / budget).
#pragma once
#include "components/registry.hpp"
#include "components/replay/replay.hpp"
#include "components/replay/sum_tree.hpp"

namespace erts {

class PrioritizedReplay final : public Replay {
 public:
  struct Config {
    std::int64_t capacity = 10000;  // as uniform (CleanRL dqn.py buffer_size)
    double alpha = 0.6;             // Schaul et al. 2016, proportional variant (Table 3)
    double beta0 = 0.4;             // Schaul et al. 2016, proportional variant (Table 3)
    double eps = 1e-6;              // OpenAI baselines' prioritized_replay_eps
    bool operator==(const Config&) const = default;
    static Config from(const ParamSet& p);
  };
  static ComponentInfo info();

  PrioritizedReplay(const Config& c, int obs_dim);

  std::int64_t add(std::span<const float> obs, int action, double reward,
                   std::span<const float> next_obs, bool terminated) override;
  std::int64_t size() const override { return ring_.size(); }
  std::int64_t capacity() const override { return ring_.capacity(); }
  void sample(int batch, rng::Generator& g, ReplayBatch& out) override;
  void update_priorities(std::span<const std::int64_t> index,
                         std::span<const double> abs_td) override;
  void set_progress(double progress) override;

  double beta() const { return beta_; }
  double max_priority() const { return max_priority_; }
  const SumTree& tree() const { return tree_; }  // leaves hold p_i^alpha

 private:
  Config c_;
  TransitionRing ring_;
  SumTree tree_;
  double max_priority_ = 1.0;  // of p (before ^alpha)
  double beta_;
};

}  // namespace erts
