// `grpo`: Group Relative Policy Optimization (Shao et al. 2024) for discrete actions, as the
// paper's Section 5 uses it on CartPole-v1 and MountainCar-v0. A categorical policy (any
// feed-forward torso; by default `mlp` with tanh), no value function. Reads top to bottom as train() does:
//
//   for iteration i = 0 .. N-1:                                  (budget.iterations = N)
//     tau_i = temperature.tau()   after set_progress(i / N); it comes from group i-1's signal
//     sample a group of G episodes with actions ~ softmax(logits / tau_i)
//       shared_start: every episode of the group resets with the same per-iteration seed
//       (the analogue of GRPO's shared prompt); otherwise each episode gets its own seed
//     A_j = (R_j - mean R) / (std R + 1e-8)  (population std: equal returns give A = 0)
//       assigned to every step of episode j
//     K epochs of minibatch Adam on the clipped surrogate
//       L = -mean min(r A, clip(r, 1-eps, 1+eps) A) + beta * mean k3(ref || pi),
//       r = exp(log pi(a|s) - log pi_old(a|s)), both at tau_i (the tau that sampled them),
//       k3 = exp(x) - x - 1 with x = log pi_ref - log pi (Schulman's k3 estimator),
//       pi_ref the initial policy, frozen; global gradient-norm clipping
//     temperature.observe(signal of group i): reward_std or mean |A|
//
// The G episodes of a group are stepped in lockstep so that the policy forward is one small
// GEMM over the live episodes, not G single-column products; the draws are taken in episode
// order, so results do not depend on that choice of batching.
//
// Logged per iteration (x = iteration): group_mean_return, group_max_return,
// group_min_return, reward_std, mean_abs_adv, tau, signal, approx_kl, clip_frac, loss,
// env_steps. Per episode (x = env steps): return, length.
#pragma once
#include <memory>
#include <vector>

#include "components/agents/agent.hpp"
#include "components/nn/adam.hpp"
#include "components/nn/mlp.hpp"
#include "components/torso/feedforward_net.hpp"
#include "components/temperature/temperature.hpp"

namespace erts {

class GrpoAgent final : public Agent {
 public:
  struct Config {
    int group_size = 20;      // G (paper Sec. 5: "group size 20")
    bool shared_start = true;
    double lr = 3e-4;         // the paper gives none: CleanRL's PPO default
    double clip = 0.2;        // PPO's epsilon (Schulman et al. 2017)
    int epochs = 4;           // K (CleanRL's update_epochs)
    int minibatch = 512;      // steps per minibatch
    double max_grad_norm = 0.5;  // CleanRL
    double beta = 0.0;        // KL penalty weight (0: none)
    bool operator==(const Config&) const = default;
    static Config from(const ParamSet& p);
  };
  static ComponentInfo info();

  GrpoAgent(const Config& c, const BuildContext& b);

  void train(TrialContext& ctx) override;
  int act(std::span<const float> obs, bool greedy, rng::Generator& g) override;
  std::vector<double> parameters() const override;

  // Group-relative advantages with the population std (exposed for tests).
  static std::vector<double> group_advantages(const std::vector<double>& returns);
  // The clipped surrogate's per-sample loss and dL/dlogp for ratio r and advantage A
  // (exposed for tests): L = -min(r A, clip(r) A), dL/dlogp = -A r where the unclipped
  // term is the minimum, else 0.
  static double surrogate(double logp, double logp_old, double adv, double clip,
                          double* dloss_dlogp);
  // k3(ref || pi) with x = logp_ref - logp and its derivative with respect to logp.
  static double k3(double logp, double logp_ref, double* dk3_dlogp);

 private:
  void update(TrialContext& ctx, rng::Generator& minibatch_rng, double tau, std::int64_t iter);

  Config c_;
  int obs_dim_, n_actions_;
  std::unique_ptr<FeedForwardNet> policy_, reference_;
  std::vector<nn::Adam<float>> adams_;  // one per parameter group of policy_
  std::vector<std::span<float>> params_, grads_;  // policy_'s groups (its buffers never move)
  std::unique_ptr<Temperature> temperature_;

  // The group's transitions (column j = step j), reused across iterations.
  nn::Matrix<float> obs_;
  std::vector<int> actions_;
  std::vector<float> logp_old_, adv_;
  // Update scratch.
  nn::Matrix<float> mb_obs_, dlogits_;
  std::vector<int> mb_actions_;
  std::vector<float> mb_logp_, mb_dlogp_, mb_logp_ref_;
  std::vector<std::size_t> order_;
};

void register_grpo(ComponentRegistry& reg);

}  // namespace erts
