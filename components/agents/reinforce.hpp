// `reinforce`: REINFORCE (Williams 1992), the Monte Carlo policy gradient, for discrete
// actions: a categorical policy softmax(logits / tau) on any feed-forward torso, no value
// function. Reads top to bottom as train() does:
//
//   repeat until budget.env_steps:
//     tau = temperature.tau()   after set_progress(env steps / budget)
//     run `episodes` episodes with a_t ~ softmax(logits(s_t) / tau) (an env without a time
//     limit: an episode ends at 100,000 steps, as grpo's)
//     G_t = r_t + gamma G_{t+1}               (each episode's returns-to-go, G_T = 0)
//     A_t = (G_t - mean G) / (std G + eps)    (normalize: the batch's steps, Bessel's std,
//                                              eps float's epsilon: PyTorch's reinforce.py)
//     one Adam step on L = -(1 / episodes) sum_t A_t log pi(a_t | s_t) at tau
//     temperature.observe(mean |G_t - mean G|: mean_abs_advantage)
//
// Without `normalize`, A_t = G_t: Williams's estimator with no baseline; the signal is still
// the spread of the returns-to-go about their mean. An episode the budget cuts short is not
// learned from. A temperature left out is `fixed` at 1 and a torso left out is the policy of
// PyTorch's examples/reinforcement_learning/reinforce.py (one hidden layer of 128 ReLU units),
// both declared as role defaults. Two departures from that script: its dropout is left out, and
// the network is initialised as every erts torso is (CleanRL's orthogonal layer_init, the
// logits' layer at gain 0.01), not by torch's default nn.Linear init. A torso written without
// its keys is as written (torso mlp: its schema's 64 x 2), as under grpo.
//
// Logged per episode (x = env steps): return, true_return, length. Per update (x = env
// steps): tau, signal, loss.
#pragma once
#include <cstddef>
#include <memory>
#include <span>
#include <vector>

#include "components/agents/agent.hpp"
#include "components/nn/adam.hpp"
#include "components/temperature/temperature.hpp"
#include "components/torso/feedforward_net.hpp"

namespace erts {

class ReinforceAgent final : public Agent {
 public:
  struct Config {
    double gamma = 0.99;    // PyTorch's reinforce.py
    double lr = 1e-2;       // PyTorch's reinforce.py
    int episodes = 1;       // episodes per update (PyTorch's reinforce.py: 1)
    bool normalize = true;  // PyTorch's reinforce.py
    bool operator==(const Config&) const = default;
    static Config from(const ParamSet& p);
  };
  static ComponentInfo info();

  explicit ReinforceAgent(const Config& c) : c_(c) {}

  void train(TrialContext& ctx) override;
  int act(std::span<const float> obs, bool greedy, rng::Generator& g) override;
  std::vector<double> parameters() const override;

  // The returns-to-go of one episode's rewards (exposed for tests).
  static std::vector<double> returns_to_go(std::span<const double> rewards, double gamma);
  // The advantages of a batch's returns-to-go: (G - mean) / (std + eps) with Bessel's std
  // (0 for one step), or G itself without normalize (exposed for tests).
  static std::vector<double> advantages(std::span<const double> returns, bool normalize);
  // The loss -(1 / episodes) sum_t adv_t logp_t and its derivative by each logp_t (exposed
  // for tests).
  template <class T>
  static double loss(std::span<const T> logp, std::span<const T> adv, int episodes,
                     std::span<T> dloss_dlogp) {
    double l = 0;
    for (std::size_t t = 0; t < logp.size(); ++t) {
      l -= static_cast<double>(adv[t]) * static_cast<double>(logp[t]);
      dloss_dlogp[t] = -adv[t] / static_cast<T>(episodes);
    }
    return l / episodes;
  }

 private:
  // One Adam step on the batch held in batch_obs_, actions_, adv_; returns the loss.
  double update(float tau);

  Config c_;
  std::unique_ptr<FeedForwardNet> policy_;
  std::vector<nn::Adam<float>> adams_;            // one per parameter group of policy_
  std::vector<std::span<float>> params_, grads_;  // policy_'s groups
  std::unique_ptr<Temperature> temperature_;

  // The batch's steps (observation t at t * obs size), reused across updates, and the
  // update's scratch.
  std::vector<float> batch_obs_;
  nn::Matrix<float> dlogits_;
  std::vector<int> actions_;
  std::vector<float> adv_, logp_, dlogp_;
};

void register_reinforce(ComponentRegistry& reg);

}  // namespace erts
