#include "components/agents/dqn.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "components/agents/boltzmann.hpp"
#include "components/roles.hpp"
#include "components/torso/torso.hpp"
#include "core/budget.hpp"
#include "core/config_fields.hpp"
#include "core/error.hpp"

namespace erts {

namespace {

std::int64_t budget_env_steps(const TrialConfig& config) {
  const Budget b = parse_budget(config);
  if (b.env_steps <= 0) throw BadInput("dqn: budget.env_steps is not set (dqn counts env steps)");
  return b.env_steps;
}

// The signals dqn provides (ComponentInfo::provides).
const std::vector<std::string> kProvides = {std::string(signal_name(Signal::td_error)),
                                            std::string(signal_name(Signal::relative_td_error))};


using Config = DqnAgent::Config;
const std::vector<Param<Config>>& params() {
  static const std::vector<Param<Config>> p = {
      param(&Config::gamma, "gamma", "discount; default: CleanRL dqn.py / SB3")
          .at_least(0.0)
          .at_most(1.0),
      param(&Config::lr, "lr", "Adam step size; default: torch.optim.Adam's").above(0.0),
      param(&Config::adam_eps, "adam_eps", "Adam epsilon; default: torch's (CleanRL, SB3)")
          .above(0.0),
      param(&Config::batch, "batch", "transitions per update; default: rl-zoo CartPole DQN")
          .at_least(1),
      param(&Config::learning_starts, "learning_starts",
            "env steps of uniform random actions before learning; default: the "
            "paper's anneal final taus (0.195, 0.293) fit 500 (CleanRL 10000, SB3 100)")
          .at_least(1),
      param(&Config::train_freq, "train_freq",
            "env steps per update; default: every step, erts's "
            "choice (CleanRL 10, SB3 4; its effect is measured: "
            "docs/results.md, DQN protocol factorial)")
          .at_least(1),
      param(&Config::target_update, "target_update",
            "env steps between target updates; default: CleanRL dqn.py "
            "target_network_frequency")
          .at_least(1),
      param(&Config::tau_polyak, "tau_polyak",
            "0: hard target copy; > 0: Polyak rate per target update "
            "(SB3's tau)")
          .at_least(0.0)
          .at_most(1.0),
      param(&Config::huber_delta, "huber_delta",
            "Huber loss threshold; default: SB3 (smooth_l1_loss)")
          .above(0.0),
      param(&Config::max_grad_norm, "max_grad_norm", "global gradient-norm clip; default: SB3 DQN")
          .above(0.0),
      param(&Config::log_every, "log_every",
            "env steps between tau/signal/loss points; default: the "
            "paper's 500-step evaluation grid")
          .at_least(1)};
  return p;
}
}  // namespace

Config DqnAgent::Config::from(const ParamSet& p) { return config_of(params(), p); }

void DqnAgent::build(std::unique_ptr<FeedForwardNet> q, std::unique_ptr<Replay> replay,
                     std::unique_ptr<Temperature> temperature) {
  q_ = std::move(q);
  target_ = q_->clone();
  params_ = q_->groups(false);
  grads_ = q_->groups(true);
  for (const auto& g : params_)
    adams_.emplace_back(static_cast<nn::Index>(g.size()), nn::AdamConfig{.lr = c_.lr, .eps = c_.adam_eps});
  const int obs_dim = static_cast<int>(q_->in());
  const int n_actions = q_->outputs(0);
  n_actions_ = n_actions;
  replay_ = std::move(replay);
  temperature_ = std::move(temperature);
  dq_ = nn::Matrix<float>::Zero(n_actions, c_.batch);
  abs_td_.assign(static_cast<std::size_t>(c_.batch), 0.0);
  const auto cap = static_cast<std::size_t>(replay_->capacity());
  next_max_.assign(cap, 0.0f);
  next_version_.assign(cap, -1);
  next_serial_.assign(cap, -1);
  stale_.reserve(static_cast<std::size_t>(c_.batch));
  stale_obs_ = nn::Matrix<float>::Zero(obs_dim, c_.batch);
  stale_q_ = nn::Matrix<float>::Zero(n_actions, c_.batch);
  batch_max_.assign(static_cast<std::size_t>(c_.batch), 0.0f);
}

void DqnAgent::target_max(const ReplayBatch& b) {
  const auto B = static_cast<std::size_t>(b.obs.cols());
  if (batch_max_.size() != B) batch_max_.assign(B, 0.0f);
  const bool cached = b.source == replay_.get() && !next_version_.empty();
  if (!cached) {  // a hand-made batch: its indices name no replay slot
    target_->forward(b.next_obs);
    const nn::Matrix<float>& next_q = target_->out(0);
    target_columns_ += static_cast<std::int64_t>(B);
    for (std::size_t j = 0; j < B; ++j)
      batch_max_[j] = next_q.col(static_cast<nn::Index>(j)).maxCoeff();
    return;
  }
  stale_.clear();
  for (std::size_t j = 0; j < B; ++j) {
    const auto slot = static_cast<std::size_t>(b.index[j]);
    if (next_version_[slot] != target_version_ || next_serial_[slot] != b.serial[j]) {
      next_version_[slot] = target_version_;  // a slot drawn twice is computed once
      next_serial_[slot] = b.serial[j];
      stale_.push_back(static_cast<int>(j));
    }
  }
  if (!stale_.empty()) {
    const auto n = static_cast<nn::Index>(stale_.size());
    if (stale_obs_.cols() < n || stale_obs_.rows() != b.next_obs.rows())
      stale_obs_.resize(b.next_obs.rows(), n);
    if (stale_q_.cols() < n || stale_q_.rows() != n_actions_) stale_q_.resize(n_actions_, n);
    for (nn::Index k = 0; k < n; ++k) stale_obs_.col(k) = b.next_obs.col(stale_[static_cast<std::size_t>(k)]);
    float* const q_out[] = {stale_q_.data()};
    target_->infer(stale_obs_.data(), n, q_out);
    target_columns_ += n;
    for (nn::Index k = 0; k < n; ++k)
      next_max_[static_cast<std::size_t>(b.index[static_cast<std::size_t>(stale_[static_cast<std::size_t>(k)])])] =
          stale_q_.col(k).maxCoeff();
  }
  for (std::size_t j = 0; j < B; ++j) batch_max_[j] = next_max_[static_cast<std::size_t>(b.index[j])];
}

double DqnAgent::tau() const {
  const double t = temperature_->tau();
  if (!std::isfinite(t) || t <= 0.0)
    throw TrialFailure("dqn: temperature tau = " + format_double(t) + " (must be finite, > 0)");
  return t;
}

DqnAgent::UpdateStats DqnAgent::update(const ReplayBatch& b) {
  const int B = static_cast<int>(b.obs.cols());
  if (B != dq_.cols()) dq_ = nn::Matrix<float>::Zero(n_actions_, B);
  if (static_cast<int>(abs_td_.size()) != B) abs_td_.assign(static_cast<std::size_t>(B), 0.0);
  const auto gamma = static_cast<float>(c_.gamma);
  const auto delta = static_cast<float>(c_.huber_delta);

  // Targets y = r + gamma (1 - terminated) max_a' Q_target(s', a'), no gradient.
  target_max(b);
  // Q(s, .) of the online network, kept for backward.
  q_->forward(b.obs);
  const nn::Matrix<float>& q = q_->out(0);

  UpdateStats s;
  double sum_abs = 0.0, sum_loss = 0.0, sum_abs_y = 0.0;
  const float inv_b = 1.0f / static_cast<float>(B);
  for (int j = 0; j < B; ++j) {
    const auto u = static_cast<std::size_t>(j);
    const float y = b.reward[u] + gamma * (1.0f - b.terminated[u]) * batch_max_[u];
    const int a = b.action[u];
    const float td = q(a, j) - y;
    const float abs_td = std::abs(td);
    const float w = b.weight[u];
    // Huber: 0.5 td^2 inside [-delta, delta], delta (|td| - delta / 2) outside.
    const float loss = abs_td <= delta ? 0.5f * td * td : delta * (abs_td - 0.5f * delta);
    sum_loss += static_cast<double>(w * loss);
    sum_abs += static_cast<double>(abs_td);
    sum_abs_y += static_cast<double>(std::abs(y));
    abs_td_[u] = static_cast<double>(abs_td);
    // dL/dQ(s, a) of the batch mean: w * clamp(td, -delta, delta) / B.
    dq_.col(j).setZero();
    dq_(a, j) = w * std::clamp(td, -delta, delta) * inv_b;
  }
  s.loss = sum_loss / B;
  s.mean_abs_td = sum_abs / B;
  if (!std::isfinite(s.loss) || !std::isfinite(s.mean_abs_td))
    throw TrialFailure("dqn: non-finite loss " + format_double(s.loss));

  // The error signal before the optimiser step (paper Sec. 3.1), and new priorities.
  temperature_->observe(Signals{.td_error = s.mean_abs_td,
                                .relative_td_error = sum_abs / (sum_abs_y + 1e-8 * B)});
  replay_->update_priorities(b.index, abs_td_);

  q_->zero_grad();
  const nn::Matrix<float>* const dq[] = {&dq_};
  q_->backward(dq);
  s.grad_norm = nn::clip_grad_norm<float>(std::span(grads_), c_.max_grad_norm);
  for (std::size_t g = 0; g < adams_.size(); ++g) adams_[g].step(params_[g], grads_[g]);
  return s;
}

void DqnAgent::update_target() {
  ++target_version_;
  if (c_.tau_polyak > 0.0)
    target_->polyak_from(*q_, c_.tau_polyak);
  else
    target_->copy_from(*q_);
}

void DqnAgent::check_parameters() const {
  if (!all_finite(*q_)) throw TrialFailure("dqn: non-finite Q-network parameter");
}

int DqnAgent::act(std::span<const float> obs, bool greedy, rng::Generator& g) {
  const nn::Vector<float>& qv = q_->single(0, obs);
  return greedy ? argmax(qv) : sample_boltzmann(qv, tau(), g);
}

std::vector<double> DqnAgent::parameters() const {
  return q_ ? drawn_values(*q_) : std::vector<double>{};
}

void DqnAgent::train(TrialContext& ctx) {
  // --- config and env ---
  const TrialConfig& config = ctx.config();
  const ComponentRegistry& reg = ctx.registry();
  const std::int64_t budget = budget_env_steps(config);
  std::unique_ptr<envs::Env> env = ctx.make_env();
  if (!env->action_space().discrete)
    throw BadInput(config.at("env").where + ": agent dqn needs a Discrete action space (" +
                   config.at("env").type + " has a Box one)");
  const int obs_dim = env->observation_space().flat_size();
  const int n_actions = env->action_space().n;

  // --- components: torso -> Q-network, replay, temperature ---
  const Roles roles(BuildContext{
      .obs_dim = obs_dim, .n_actions = n_actions, .config = &config, .registry = &reg});
  if (!roles.has<Temperature>()) throw BadInput("dqn: the trial config has no temperature role");
  // The Q-network from the torso (one head: a Q-value per action, gain 1), with the replay
  // and the temperature.
  {
    rng::Generator init = ctx.stream(Stream::init);
    build(roles.make<Torso>()->feedforward(
              NetRequest{.obs_shape = env->observation_space().shape,
                         .heads = {{.out = n_actions, .gain = 1.0}},
                         .where = roles.find<Torso>()->where},
              init),
          roles.make<Replay>(), roles.make<Temperature>());
  }

  rng::Generator env_rng = ctx.stream(Stream::env);
  rng::Generator explore = ctx.stream(Stream::explore);
  rng::Generator replay_rng = ctx.stream(Stream::replay);

  TrialLog& log = ctx.log();
  Series& log_return = log.series("return");
  Series& log_true_return = log.series("true_return");
  Series& log_length = log.series("length");
  Series& log_tau = log.series("tau");
  Series& log_signal = log.series("signal");
  Series& log_loss = log.series("loss");

  // --- rollout state ---
  std::vector<float> obs(static_cast<std::size_t>(obs_dim)), next_obs(obs.size());
  // The first reset draws a Gymnasium-style int32 seed; later resets continue the env's own
  // generator (agent.hpp).
  env->reset(static_cast<std::uint64_t>(env_rng.integers(0, std::int64_t{1} << 31)), obs);
  double ep_return = 0.0, ep_true_return = 0.0;
  std::int64_t ep_length = 0;
  double loss_sum = 0.0;
  std::int64_t loss_count = 0;
  ReplayBatch batch;
  batch.resize(obs_dim, c_.batch);

  for (std::int64_t t = 1;; ++t) {  // t: env steps after this iteration's step
    // --- act ---
    int a;
    if (t - 1 < c_.learning_starts)
      a = static_cast<int>(explore.integers(0, n_actions));
    else
      a = sample_boltzmann(q_->single(0, std::span<const float>(obs)), tau(), explore);

    // --- step, store ---
    const envs::StepResult r = env->step(a, next_obs);
    replay_->add(obs, a, r.reward, next_obs, r.terminated);
    ep_return += r.reward;
    ep_true_return += r.true_reward;
    ++ep_length;
    if (r.terminated || r.truncated) {
      log_return.add(static_cast<double>(t), ep_return);
      log_true_return.add(static_cast<double>(t), ep_true_return);
      log_length.add(static_cast<double>(t), static_cast<double>(ep_length));
      ep_return = ep_true_return = 0.0;
      ep_length = 0;
      env->reset(std::nullopt, obs);
    } else {
      std::swap(obs, next_obs);
    }

    // --- learn ---
    temperature_->set_progress(
        std::clamp(static_cast<double>(t - c_.learning_starts) / static_cast<double>(budget),
                   0.0, 1.0));
    replay_->set_progress(static_cast<double>(t) / static_cast<double>(budget));
    if (t >= c_.learning_starts && t % c_.train_freq == 0) {
      replay_->sample(c_.batch, replay_rng, batch);
      const UpdateStats s = update(batch);
      loss_sum += s.loss;
      ++loss_count;
    }
    if (t >= c_.learning_starts && t % c_.target_update == 0) update_target();

    // --- log ---
    if (t % c_.log_every == 0) {
      log_tau.add(static_cast<double>(t), tau());
      if (std::isfinite(temperature_->signal()))
        log_signal.add(static_cast<double>(t), temperature_->signal());
      if (loss_count > 0) {
        log_loss.add(static_cast<double>(t), loss_sum / static_cast<double>(loss_count));
        loss_sum = 0.0;
        loss_count = 0;
      }
      check_parameters();
    }
    if (!ctx.on_env_steps(t, *this)) break;
  }
  check_parameters();
  tau();
}

ComponentInfo DqnAgent::info() {
  ComponentInfo i;
  i.role = "agent";
  i.name = "dqn";
  i.doc = "DQN with Boltzmann exploration softmax(Q/tau) (Mnih et al. 2015; paper Tables 1-2)";
  i.schema = schema_of(params());
  i.provides = [](const ParamSet&) { return kProvides; };
  i.discount = ComponentInfo::Discount{.key = "gamma"};
  i.uses = {"torso", "replay", "temperature"};
  i.required_roles = {"torso", "replay", "temperature"};
  i.role_types = {{"replay", {"uniform", "prioritized"}}};
  i.role_needs = {{std::string(RoleOf<Torso>::name), std::string(kFeedForwardTorso)},
                  {"env", std::string(envs::kDiscreteActions)}};
  return i;
}

}  // namespace erts
