// PpoAgent::Impl: what a trained ppo agent holds. The trial's parts (objective, advantage,
// entropy, temperature, normaliser), and the actor-critic its torso builds with two heads, the
// policy's outputs and the value: a feed-forward torso's network (mlp: an actor MLP and a
// critic MLP; conv: the shared encoder and a linear layer each) or a recurrent torso's (lstm:
// the LSTM, or one each, and a linear layer each); with log_std (continuous) and the Adam
// groups. Evaluation (act), and one minibatch's forward and backward pass (feed-forward or
// recurrent) and loss. No torso kind is named here: a new torso of either kind runs as is.
#pragma once
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "components/agents/ppo.hpp"
#include "components/agents/ppo_rollout.hpp"
#include "components/agents/ppo_sampler.hpp"
#include "components/roles.hpp"
#include "components/torso/feedforward_net.hpp"
#include "components/torso/recurrent_net.hpp"
#include "envs/env.hpp"
#include "envs/rng/generator.hpp"

namespace erts {

struct PpoAgent::Impl {
  using Mat = ppo::Mat;
  using Vec = ppo::Vec;

  // Parts.
  std::unique_ptr<Objective> objective;
  std::unique_ptr<Advantage> advantage;
  std::unique_ptr<EntropyBonus> entropy;
  std::unique_ptr<Temperature> temperature;  // null: tau = 1
  PerStateTemperature* per_state = nullptr;   // its per-state face, when it has one
  Normalizer norm;

  // Shapes.
  bool discrete = true;
  int obs_dim = 0, out_dim = 0, act_dim = 0;
  std::vector<float> act_low, act_high;

  // Networks: a feed-forward torso's (net) or a recurrent torso's (rnet); head 0 the policy's
  // outputs, head 1 the value.
  std::unique_ptr<FeedForwardNet> net;
  std::unique_ptr<RecurrentNet> rnet;
  bool recurrent = false;
  // A network whose heads share features (conv's encoder) and a per-state temperature: it
  // reads those features (the latent state, stop-gradient), not the observation: tau(s) from
  // u(latent), its world model predicting the next latent from the latent and the action.
  // lat / next_lat: a rollout's, computed after it.
  bool reads_features() const { return net && net->features() > 0; }
  Mat lat, next_lat;
  // What a per-state temperature reads for the last eval_outputs(): the shared features when
  // the network has them.
  std::span<const float> eval_state() const {
    if (reads_features())
      return {net->last_features().data(), static_cast<std::size_t>(net->last_features().rows())};
    return eval_obs;
  }
  std::vector<float> log_std, log_std_grad;
  // One per parameter group: the network's heads, log_std, then its trunk.
  std::vector<std::unique_ptr<nn::Adam<float>>> adams;

  // The torso's network from the init stream (in the torso's order), and log_std; then, once
  // the temperature is built, one Adam per parameter group.
  void build_networks(const envs::Space& obs_space, const Roles& roles, rng::Generator init);
  void make_adams(double lr, double eps);

  // Evaluation scratch (eval_state: a recurrent network's state of the episode evaluated).
  std::vector<float> eval_obs;
  RecurrentNet::State eval_rstate;
  Vec eval_lse, eval_act;

  double tau_at(std::span<const float> obs);

  // Policy outputs of one normalised observation for evaluation (advances the eval LSTM state).
  const Vec& eval_outputs(std::span<const float> raw);

  // The parameter groups in the Adams' order (grads: their gradients).
  std::vector<std::span<float>> groups(bool grads);
  std::vector<std::span<float>> param_groups() { return groups(false); }
  std::vector<std::span<float>> grad_groups() { return groups(true); }
  void zero_grad();
  double clip_and_step(double max_norm, double lr);

  // Minibatch scratch.
  Mat mb_obs, mb_act_c, lse, dout, dmean, dlse, dv, dcol;
  RecurrentNet::State mb_s0;
  std::vector<int> mb_act_d;
  std::vector<float> mb_logp_old, mb_adv, mb_ret, mb_vold, mb_tau, mb_w, logp, ent, dlogp, dent;
  std::vector<std::uint8_t> mb_resets;

  struct Stats {
    double kl = 0, clip = 0, ent = 0, pg = 0, vl = 0, n = 0, grad_norm = 0, updates = 0;
    double mb_kl = 0, mb_n = 0;  // the last minibatch's approx_kl sum and size (target_kl)
  };

  // The minibatch of `units` (weights w) gathered from the ring into the mb_* scratch.
  // Feed-forward: one column per sample unit; recurrent: time-major, column t * E + j, each
  // unit T steps of N envs.
  void gather(const ppo::RolloutRing& ring, const std::vector<ppo::Unit>& units,
              const std::vector<float>& w, int T, int N);
  // The gathered minibatch forward through the torso and heads, its loss, and backward:
  // fills every group's gradients (zeroed before), adds to stats.
  void forward_backward(const ppo::RolloutRing& ring, const std::vector<ppo::Unit>& units,
                        double vf_coef, bool norm_adv, Stats& st);
  void forward_backward_recurrent(const ppo::RolloutRing& ring, const std::vector<ppo::Unit>& units,
                                  double vf_coef, bool norm_adv, Stats& st);
  void forward_backward_feedforward(double vf_coef, bool norm_adv, Stats& st);

  // The loss of one gathered minibatch given the heads' outputs `out` (out_dim x m) and
  // values `v` (1 x m): fills dout and dv (dL/d outputs) and log_std_grad, adds to stats.
  void loss_grads(const Mat& out, const Mat& v, double vf_coef, bool norm_adv, Stats& st);
};

}  // namespace erts
