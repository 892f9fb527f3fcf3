// `ppo`: Proximal Policy Optimization (Schulman et al. 2017) as CleanRL's
// ppo_continuous_action.py and ppo_atari_lstm.py do it, composed from the trial's roles:
//
//   torso        mlp (separate actor and critic MLPs, CleanRL's continuous agent; tanh unless
//                the manifest says otherwise) | lstm (one LSTM, linear actor and critic heads,
//                CleanRL's recurrent agent; shared_critic: false gives the critic its own)
//   objective    ppo_clip (default) | vanilla_pg
//   advantage    gae (default) | monte_carlo
//   entropy      none (default, CleanRL continuous: ent_coef 0) | fixed | tau_coupled
//   replay       none (default) | prioritized (alpha, beta0, eps; K = agent.replay_rollouts)
//   normalize    running (obs and reward, Gymnasium's wrappers) | absent: none
//   temperature  any (default: none, tau = 1). Discrete: softmax(logits / tau). Continuous:
//                the policy's std is multiplied by tau (paper Sec. 3.3), a constant to the
//                gradient; the tau that sampled each action is stored and the update's ratio
//                uses it. A per-state temperature answers tau_at(obs) per sample.
//
// train(), top to bottom, for each of budget.env_steps / (num_envs * num_steps) iterations
// (the steps are PpoRun's, ppo_run.hpp):
//   schedule: lr annealed linearly to 0 (anneal_lr, CleanRL)
//   collect_rollout: num_steps steps of num_envs envs, stepped in turn in this one thread, into
//     the ring's current rollout (ppo_rollout.hpp); each action from the explore stream; a
//     time-limit truncation is not a terminal state: its reward gets + gamma V(final
//     observation) (SB3's handling; CleanRL treats it as terminal), and the env is reset at
//     once (autoreset), continuing its own generator
//   compute_advantages: advantages and returns (the advantage role), the signals td_error
//     (mean |delta|) and mean_abs_advantage (mean |A| before normalisation) observed by the
//     temperature
//   update: `epochs` passes (the objective's, or update_epochs); each pass splits the units
//     into num_minibatches minibatches (units: samples for mlp, whole env rollouts for lstm,
//     so num_envs must be a multiple of num_minibatches with an lstm; ppo_sampler.hpp); per
//     minibatch (ppo_actor_critic.hpp): advantages normalised (norm_adv), loss = policy loss +
//     vf_coef value loss - entropy coef * H, global gradient-norm clip (max_grad_norm), Adam
//     (eps 1e-5, CleanRL).
//     Prioritized replay: each minibatch draws its units with replacement from the last K
//     rollouts, P(unit) ~ (|A| + eps)^alpha (mean |A| over a sequence's steps for an lstm),
//     importance weights (N P)^-beta / max, beta annealed from beta0 to 1 over the budget;
//     the ratio is against the stored behaviour log-probs. With K > 1 an older rollout keeps
//     the advantages and returns computed when it was collected (stale: the critic has moved
//     since); they are not recomputed.
//   log_iteration; then the best policy by rolling-50 training return and, when one is due,
//     a checkpoint (ppo_checkpoint.cpp: the trial's whole state, described once)
//
// LSTM: the state is stored at each rollout's start and reset to zero where an episode
// starts; the update recomputes it through each rollout with the same resets and
// backpropagates through the whole rollout (torso bptt 0) or chunks of bptt steps. Cost: a
// minibatch of E env rollouts of T steps is one T-step recurrence of batch E, forward and
// backward, each step a (4H x H) x (H x E) product.
//
// Curves: return, true_return, length (x = env steps at the episode's end), episode (x =
// episode index, y = env steps at its end), and per iteration (x = env steps): approx_kl,
// clip_frac, entropy, explained_variance, value_loss, policy_loss, lr, tau, tau_std, signal.
// sps (env steps per second, wall clock) is logged too but kept out of the digest
// (trial_log.hpp).
#pragma once
#include <memory>
#include <optional>
#include <vector>

#include "components/advantage/advantage.hpp"
#include "components/agents/agent.hpp"
#include "components/entropy/entropy.hpp"
#include "components/nn/adam.hpp"
#include "components/nn/lstm.hpp"
#include "components/nn/mlp.hpp"
#include "components/normalize/running.hpp"
#include "components/objective/objective.hpp"
#include "components/replay/sum_tree.hpp"
#include "components/temperature/per_state.hpp"
#include "components/temperature/temperature.hpp"

namespace erts {

class PpoAgent final : public Agent {
 public:
  // Defaults: CleanRL ppo_continuous_action.py unless a line says otherwise.
  struct Config {
    int num_envs = 1;
    int num_steps = 2048;
    int num_minibatches = 32;
    int update_epochs = 10;
    double lr = 3e-4;
    bool anneal_lr = true;
    double adam_eps = 1e-5;
    double max_grad_norm = 0.5;
    bool norm_adv = true;
    double vf_coef = 0.5;
    bool bootstrap_truncation = true;  // SB3; CleanRL: false (truncation treated as terminal)
    int replay_rollouts = 1;           // K for replay prioritized
    std::int64_t max_episodes = 0;     // an episode budget (0: none)
    double target_kl = 0;              // CleanRL's target_kl early stop (0: off)
    bool operator==(const Config&) const = default;
    static Config from(const ParamSet& p);
  };
  static ComponentInfo info();

  PpoAgent(const Config& c, const BuildContext& b);
  ~PpoAgent() override;

  void train(TrialContext& ctx) override;
  int act(std::span<const float> obs, bool greedy, rng::Generator& g) override;
  void act_continuous(std::span<const float> obs, bool greedy, rng::Generator& g,
                      std::span<float> action) override;
  void begin_episode() override;
  std::vector<double> parameters() const override;

  struct Impl;

 private:
  Config c_;
  BuildContext b_;
  std::unique_ptr<Impl> m_;
};

void register_ppo(ComponentRegistry& reg);

}  // namespace erts
