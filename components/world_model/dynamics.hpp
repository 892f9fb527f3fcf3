// World model `dynamics` (role world_model; provides "world_model"): an MLP f(s, a) that
// predicts the state change, s' ~ s + f(s, a), trained after every rollout on the agent's
// recent transitions, and the signal it gives per-state ERTS: the H-step chained prediction
// error (the paper, Sec. 6, H = 5).
//
// Data. The transitions a per-state agent shows its temperature (RolloutTransitions): s_t and
// s_{t+1} in the observation space the policy sees (normalised by ppo's `normalize` role when
// present, raw otherwise: the error is measured in those units, so kappa is too), the action
// sent to the env (Box: clipped to the bounds; Discrete(n): one-hot). The model keeps the last
// `rollouts` rollouts (a ring of capacity rollouts x steps x envs transitions).
//
// Training (each rollout): the new transitions join the ring, then `epochs` x (transitions in
// one rollout) samples are drawn in minibatches of `batch_size`, each minibatch one Adam step
// (lr, no gradient clipping; nn::TrainedMLP::fit_drawn) on
//     L = 1 / (B d) sum_j sum_i (f_i(s_j, a_j) - (s'_j - s_j)_i)^2        (mean squared error).
// prioritized = true (default) draws samples with probability proportional to the model's own
// last one-step error (RMS over state dims, + 1e-3 so none starves): a new transition enters
// with the largest priority in the ring (PER's rule), a sampled one takes the error of the
// batch's forward pass, and the current rollout's take their one-step error from the chained
// error pass below. No importance weights (the model is a regressor asked to be good where it
// is bad, not an unbiased estimate). This prioritisation is the model's own: it does not depend
// on the policy's `replay` role, so "no prioritized replay" in an ablation does not switch it
// off. prioritized = false: uniform shuffled passes over the ring.
//
// The chained error, for each step t of a rollout (env e):
//     s^_0 = s_t,  s^_{k+1} = s^_k + f(s^_k, a_{t+k})      (the model fed its own predictions
//                                                          along the logged actions)
//     e_t = 1/L sum_{k=1..L} sqrt( 1/d sum_i (s^_k - s_{t+k})_i^2 )
// i.e. the mean over the chain's steps of the RMS error over the d state dims, in observation
// units (no further scaling). L = min(H, steps available): the chain stops after the step on
// which the episode ended (the target there is the episode's final observation, so the model
// is never asked to predict across a reset), and at the rollout's end (its last target is the
// logged next observation of the rollout's last step). A step near either end averages over
// the L < H steps it has; L >= 1 always.
#pragma once
#include "components/nn/flat_state.hpp"
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "components/nn/mlp.hpp"
#include "components/nn/trained_mlp.hpp"
#include "components/registry.hpp"
#include "components/replay/sum_tree.hpp"
#include "components/temperature/per_state.hpp"

namespace erts {

class DynamicsModel {
 public:
  struct Config {
    int width = 128;  // the models are small next to a 64x64 policy update (see the cost
    int depth = 2;    // split in tests/components/erts_per_state_test.cpp); 2 x 128 is a
                      // common PETS/MBPO-style dynamics net scaled down
    nn::Activation activation = nn::Activation::relu;
    double lr = 1e-3;       // Adam's default
    int epochs = 2;         // samples per rollout = epochs x rollout size
    int batch_size = 256;
    int horizon = 5;        // H (the paper, Sec. 6)
    bool prioritized = true;
    int rollouts = 4;       // the ring keeps the last `rollouts` rollouts' transitions
    bool operator==(const Config&) const = default;
    static Config from(const ParamSet& p);
  };
  static ComponentInfo info();

  DynamicsModel(const Config& c, int obs_dim, int act_dim);

  const Config& config() const { return c_; }
  int obs_dim() const { return d_; }
  int act_dim() const { return a_; }
  nn::MLP<float>& net() { return mlp_.net(); }
  const nn::MLP<float>& net() const { return mlp_.net(); }

  // Draws the network's weights (orthogonal, gain sqrt 2 / 1 on the head, zero biases).
  void init(rng::Generator& g);
  // Checkpoints: the network, Adam, the transition ring and its priorities.
  void save(nn::FlatWriter& w) const;
  void load(nn::FlatReader& r);
  // Adds the rollout's transitions to the ring and trains; returns the mean minibatch loss L.
  double train(const RolloutTransitions& r, rng::Generator& g);
  // The chained error e_t of every column of r (size steps x envs, column t * envs + e). When
  // the rollout's transitions are the last ones added to the ring (train() just ran on r),
  // their priorities become their one-step errors.
  void chained_errors(const RolloutTransitions& r, std::vector<float>& out);

  // The loss L of predictions (d x B) against targets (s' - s, d x B), and dL/dpred into grad
  // when given.
  template <class T>
  static double mse(const nn::Matrix<T>& pred, const nn::Matrix<T>& target, nn::Matrix<T>* grad) {
    const double scale = 1.0 / static_cast<double>(pred.size());
    double loss = 0;
    if (grad) grad->resize(pred.rows(), pred.cols());
    for (nn::Index j = 0; j < pred.cols(); ++j)
      for (nn::Index i = 0; i < pred.rows(); ++i) {
        const double e = static_cast<double>(pred(i, j)) - static_cast<double>(target(i, j));
        loss += e * e;
        if (grad) (*grad)(i, j) = static_cast<T>(2.0 * e * scale);
      }
    return loss * scale;
  }

 private:
  Config c_;
  int d_, a_;
  nn::TrainedMLP mlp_;
  // The ring of transitions: inputs [s; a] and targets s' - s, one column each.
  nn::Matrix<float> x_, y_;
  std::int64_t cap_ = 0, size_ = 0, next_ = 0, last_start_ = -1, last_n_ = 0;
  std::optional<SumTree> tree_;
  double max_prio_ = 1.0;
  // scratch
  nn::Matrix<float> by_;
  std::vector<float> s_, in_, pred_;
};

void register_world_models(ComponentRegistry& reg);

template <>
struct RoleOf<DynamicsModel> {
  static constexpr std::string_view name = "world_model";
};

}  // namespace erts
