// `dqn`: Deep Q-learning (Mnih et al. 2015) with Boltzmann exploration softmax(Q / tau), the
// agent of the paper's Tables 1-2. The paper calls it "tabular DQN" but uses one network for
// every method; erts uses an MLP Q-network (torso `mlp`) and says so.
//
// Composed from four slots of the trial config: torso (the Q-network: any feed-forward torso,
// components/torso/feedforward_net.hpp, with one head of a Q-value per action), replay
// (uniform | prioritized), temperature (tau of the behaviour policy) and the env. Provides the
// signal "td_error": after each update the temperature observes the training batch's mean raw
// |TD error|, computed before the optimiser step (paper Sec. 3.1).
//
// Training loop (train(), top to bottom): random actions from the explore stream for the
// first learning_starts steps, then softmax(Q / tau); every env step goes to replay; from
// learning_starts on, every train_freq steps one update on a batch: Huber loss on
// Q(s, a) - (r + gamma (1 - terminated) max_a' Q_target(s', a')), importance-weighted for
// prioritized replay, gradient-norm clip, Adam; every target_update steps the target network
// is copied (or Polyak-averaged, tau_polyak > 0).
//
// Schedule clocks, t = env steps so far (after the step):
//   temperature progress = clamp((t - learning_starts) / budget, 0, 1)   (linear_anneal.hpp)
//   replay progress      = t / budget                                    (prioritized beta)
//
// Streams (agent.hpp): init -> Q-network weights only (so every variant of a seed starts from
// the same network); env -> the first reset's seed; explore -> every action; replay -> every
// batch.
//
// Curves (x = env steps): return, true_return, length per training episode; tau, signal
// (when finite) and loss (mean over the updates since the last point) every log_every steps.
#pragma once
#include <memory>
#include <optional>
#include <vector>

#include "components/agents/agent.hpp"
#include "components/nn/adam.hpp"
#include "components/torso/feedforward_net.hpp"
#include "components/replay/replay.hpp"
#include "components/temperature/temperature.hpp"

namespace erts {

class DqnAgent final : public Agent {
 public:
  // The paper gives none of these; manifests/defaults/dqn.yaml says where each comes from.
  struct Config {
    double gamma = 0.99;             // discount (CleanRL dqn.py, SB3)
    double lr = 1e-3;                // Adam step size (torch.optim.Adam's default)
    double adam_eps = 1e-8;          // Adam epsilon (torch's default, as CleanRL and SB3)
    int batch = 64;                  // transitions per update (rl-zoo's CartPole DQN)
    int learning_starts = 500;       // env steps of uniform random actions before learning
    int train_freq = 1;              // env steps per update
    int target_update = 500;         // env steps between target updates (CleanRL dqn.py)
    double tau_polyak = 0.0;         // 0: hard copy; > 0: target <- tau q + (1 - tau) target
    double huber_delta = 1.0;        // Huber loss threshold (SB3's smooth_l1_loss)
    double max_grad_norm = 10.0;     // global gradient-norm clip (SB3 DQN)
    int log_every = 500;             // env steps between tau / signal / loss points
    bool operator==(const Config&) const = default;
    static Config from(const ParamSet& p);
  };
  static ComponentInfo info();

  explicit DqnAgent(const Config& c) : c_(c) {}

  void train(TrialContext& ctx) override;
  int act(std::span<const float> obs, bool greedy, rng::Generator& g) override;
  std::vector<double> parameters() const override;

  // --- The pieces train() is made of, public for tests. ---
  // Takes the Q-network (a torso's network with one head, a Q-value per action), makes its
  // target copy and one Adam per parameter group, and takes the replay and the temperature.
  void build(std::unique_ptr<FeedForwardNet> q, std::unique_ptr<Replay> replay,
             std::unique_ptr<Temperature> temperature);
  struct UpdateStats {
    double loss = 0;         // weighted mean Huber loss of the batch
    double mean_abs_td = 0;  // mean raw |TD error| (the td_error signal)
    double grad_norm = 0;    // before clipping
  };
  // One gradient step on `b`. Feeds the temperature (observe) and, for prioritized replay,
  // the new priorities. Throws TrialFailure on a non-finite loss.
  UpdateStats update(const ReplayBatch& b);
  void update_target();
  double tau() const;  // the temperature's tau, checked finite and positive

  // Columns (transitions) put through the target network so far: with the cache, fewer
  // than updates x batch.
  std::int64_t target_columns() const { return target_columns_; }

  const Config& config() const { return c_; }
  FeedForwardNet& q_network() { return *q_; }
  // Write access to the target network drops the target-value cache (update()).
  FeedForwardNet& target_network() {
    ++target_version_;
    return *target_;
  }
  Replay& replay() { return *replay_; }
  Temperature& temperature() { return *temperature_; }

 private:
  void check_parameters() const;

  Config c_;
  int n_actions_ = 0;
  std::unique_ptr<FeedForwardNet> q_, target_;
  std::vector<nn::Adam<float>> adams_;  // one per parameter group of q_
  std::vector<std::span<float>> params_, grads_;  // q_'s groups (its buffers never move)
  std::unique_ptr<Replay> replay_;
  std::unique_ptr<Temperature> temperature_;
  // update() scratch, sized once by build()
  nn::Matrix<float> dq_;
  std::vector<double> abs_td_;
  // The target-value cache: next_max_[slot] = max_a' Q_target(s', a') of the transition
  // next_serial_[slot], valid while next_version_[slot] == target_version_. The target
  // network changes only at update_target() (or through target_network()), so a transition
  // sampled k times between two target updates costs one target forward instead of k.
  // Bit-identical to no cache: a column's forward is the same bits in any batch
  // (nn/kernels.hpp). Batches not sampled from this agent's replay bypass it.
  std::vector<float> next_max_;
  std::vector<std::int64_t> next_serial_, next_version_;
  std::int64_t target_version_ = 0;
  std::int64_t target_columns_ = 0;
  std::vector<int> stale_;          // batch columns whose slot needs a target forward
  nn::Matrix<float> stale_obs_;     // their s', obs_dim x batch (the first stale_.size() used)
  nn::Matrix<float> stale_q_;       // the target network's outputs for them
  std::vector<float> batch_max_;    // max_a' Q_target(s', a') per batch column
  void target_max(const ReplayBatch& b);
};

}  // namespace erts
