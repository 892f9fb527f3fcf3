// PpoAgent::Impl: what a trained ppo agent holds. The trial's parts (objective, advantage,
// entropy, temperature, normaliser), and the actor-critic networks of its torso: a
// feed-forward torso's network with two heads, the policy's outputs and the value (mlp: an
// actor MLP and a critic MLP; conv: the shared encoder and a linear layer each; any other
// feed-forward torso the same way, components/torso/feedforward_net.hpp), or lstm's one LSTM
// (or one each) with linear heads; with log_std (continuous) and the Adam groups. Evaluation
// (act), and one minibatch's forward and backward pass (feed-forward or recurrent) and loss.
#pragma once
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "components/agents/ppo.hpp"
#include "components/agents/ppo_rollout.hpp"
#include "components/agents/ppo_sampler.hpp"
#include "components/nn/lstm.hpp"
#include "components/nn/mlp.hpp"
#include "components/roles.hpp"
#include "components/torso/feedforward_net.hpp"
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

  // Networks: a feed-forward torso's (net: head 0 the policy's outputs, head 1 the value), or
  // the recurrent path's (lstm: the LSTM(s), and the actor and critic linear heads on it).
  std::unique_ptr<FeedForwardNet> net;
  bool recurrent = false, shared = true;
  std::optional<nn::MLP<float>> actor, critic;
  std::optional<nn::LSTM<float>> lstm, lstm_c;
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
  // One per parameter group: the network's heads, log_std, then its trunk (feed-forward: the
  // network's shared groups; recurrent: lstm, lstm_c).
  std::vector<std::unique_ptr<nn::Adam<float>>> adams;

  // The torso's networks from the init stream (feed-forward: the torso's draws; recurrent: the
  // LSTM(s) first, then the actor, then the critic), and log_std; then, once the temperature
  // is built, one Adam per parameter group.
  void build_networks(const envs::Space& obs_space, const Roles& roles, rng::Generator init);
  void make_adams(double lr, double eps);

  // Evaluation scratch.
  std::vector<float> eval_obs;
  Vec eval_h, eval_c, eval_hc, eval_cc;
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
  Mat mb_obs, mb_act_c, lse, dout, dmean, dlse, dv, dhs_a, dhs_c, dcol, h0, c0, h0c, c0c;
  std::vector<int> mb_act_d;
  std::vector<float> mb_logp_old, mb_adv, mb_ret, mb_vold, mb_tau, mb_w, logp, ent, dlogp, dent;
  std::vector<std::uint8_t> mb_resets;

  struct Stats {
    double kl = 0, clip = 0, ent = 0, pg = 0, vl = 0, n = 0, grad_norm = 0, updates = 0;
    double mb_kl = 0, mb_n = 0;  // the last minibatch's approx_kl sum and size (target_kl)
  };

  // The minibatch of `units` (weights w) gathered from the ring into the mb_* scratch. mlp:
  // one column per sample unit; lstm: time-major, column t * E + j, each unit T steps of N envs.
  void gather(const ppo::RolloutRing& ring, const std::vector<ppo::Unit>& units,
              const std::vector<float>& w, int T, int N);
  // The gathered minibatch forward through the torso and heads, its loss, and backward:
  // fills every group's gradients (zeroed before), adds to stats.
  void forward_backward(const ppo::RolloutRing& ring, const std::vector<ppo::Unit>& units,
                        double vf_coef, bool norm_adv, Stats& st);
  void forward_backward_lstm(const ppo::RolloutRing& ring, const std::vector<ppo::Unit>& units,
                             double vf_coef, bool norm_adv, Stats& st);
  void forward_backward_feedforward(double vf_coef, bool norm_adv, Stats& st);

  // The loss of one gathered minibatch given the heads' outputs `out` (out_dim x m) and
  // values `v` (1 x m): fills dout and dv (dL/d outputs) and log_std_grad, adds to stats.
  void loss_grads(const Mat& out, const Mat& v, double vf_coef, bool norm_adv, Stats& st);
};

}  // namespace erts
