#include "components/agents/grpo.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "components/nn/categorical.hpp"
#include "components/roles.hpp"
#include "components/torso/torso.hpp"
#include "core/budget.hpp"
#include "core/config_fields.hpp"
#include "core/error.hpp"
#include "envs/rng/shuffle.hpp"

namespace erts {
namespace {

using Cat = nn::Categorical<float>;

std::int64_t budget_iterations(const TrialConfig& cfg) {
  const Budget b = parse_budget(cfg);
  if (b.iterations <= 0)
    throw BadInput("agent grpo needs budget.iterations > 0 (the paper: 150 on CartPole, 200 on "
                   "MountainCar)");
  return b.iterations;
}

void check_finite(double v, const char* what, std::int64_t iter) {
  if (!std::isfinite(v))
    throw TrialFailure(std::string("grpo: non-finite ") + what + " at iteration " +
                       std::to_string(iter));
}


using Config = GrpoAgent::Config;
const std::vector<Param<Config>>& params() {
  static const std::vector<Param<Config>> p = {
      param(&Config::group_size, "group_size", "episodes per group G (paper Sec. 5: 20)")
          .at_least(2),
      param(&Config::shared_start, "shared_start",
            "every episode of a group resets with the same seed (GRPO's shared prompt)"),
      param(&Config::lr, "lr", "Adam learning rate (paper gives none; CleanRL PPO default)")
          .above(0.0),
      param(&Config::clip, "clip", "surrogate clip epsilon (Schulman et al. 2017)")
          .above(0.0)
          .at_most(1.0),
      param(&Config::epochs, "epochs", "K epochs of minibatch updates per group (CleanRL)")
          .at_least(1),
      param(&Config::minibatch, "minibatch", "steps per minibatch").at_least(1),
      param(&Config::max_grad_norm, "max_grad_norm", "global gradient-norm clip (CleanRL)")
          .above(0.0),
      param(&Config::beta, "beta", "KL penalty weight to the frozen initial policy, k3 (0: off)")
          .at_least(0.0),
  };
  return p;
}
}  // namespace

Config GrpoAgent::Config::from(const ParamSet& p) { return config_of(params(), p); }

ComponentInfo GrpoAgent::info() {
  ComponentInfo i;
  i.role = "agent";
  i.name = "grpo";
  i.doc = "Group Relative Policy Optimization: categorical policy, group-normalised returns, "
          "clipped surrogate, no value function (Shao et al. 2024; paper Sec. 5)";
  i.schema = schema_of(params());
  i.provides = [](const ParamSet&) {
    return std::vector<std::string>{std::string(signal_name(Signal::reward_std)),
                                    std::string(signal_name(Signal::mean_abs_advantage))};
  };
  i.discount = ComponentInfo::Discount{.key = "", .fixed = 1.0};  // a group's returns: plain sums
  i.uses = {"torso", "temperature"};
  i.required_roles = {"temperature"};
  i.role_needs = {{std::string(RoleOf<Torso>::name), std::string(kFeedForwardTorso)},
                  {"env", std::string(envs::kDiscreteActions)}};
  i.role_defaults = {{"torso", {.type = "mlp", .params = {{"activation", "tanh"}},
                                .source = "CleanRL ppo.py's tanh actor", .when_written = false}}};
  return i;
}

GrpoAgent::GrpoAgent(const Config& c, const BuildContext& b)
    : c_(c), obs_dim_(b.obs_dim), n_actions_(b.n_actions) {
  if (n_actions_ <= 0) throw BadInput("agent grpo needs a Discrete action space");
}

std::vector<double> GrpoAgent::group_advantages(const std::vector<double>& returns) {
  const double n = static_cast<double>(returns.size());
  double mean = 0;
  for (double r : returns) mean += r;
  mean /= n;
  double var = 0;
  for (double r : returns) var += (r - mean) * (r - mean);
  const double std = std::sqrt(var / n);  // population std (numpy's default ddof=0)
  std::vector<double> a(returns.size());
  for (std::size_t i = 0; i < returns.size(); ++i) a[i] = (returns[i] - mean) / (std + 1e-8);
  return a;
}

double GrpoAgent::surrogate(double logp, double logp_old, double adv, double clip,
                            double* dloss_dlogp) {
  const double r = std::exp(logp - logp_old);
  const double unclipped = r * adv;
  const double clipped = std::clamp(r, 1.0 - clip, 1.0 + clip) * adv;
  if (unclipped <= clipped) {
    if (dloss_dlogp) *dloss_dlogp = -adv * r;
    return -unclipped;
  }
  if (dloss_dlogp) *dloss_dlogp = 0.0;  // clipped: r is outside [1-eps, 1+eps], flat there
  return -clipped;
}

double GrpoAgent::k3(double logp, double logp_ref, double* dk3_dlogp) {
  const double x = logp_ref - logp;
  if (dk3_dlogp) *dk3_dlogp = 1.0 - std::exp(x);
  return std::exp(x) - x - 1.0;
}

int GrpoAgent::act(std::span<const float> obs, bool greedy, rng::Generator& g) {
  const auto& logits = policy_->single(0, obs);
  if (greedy) return Cat::argmax(logits);
  return Cat::sample(logits, static_cast<float>(temperature_->tau()), g);
}

std::vector<double> GrpoAgent::parameters() const {
  return policy_ ? drawn_values(*policy_) : std::vector<double>{};
}

void GrpoAgent::train(TrialContext& ctx) {
  const std::int64_t n_iter = budget_iterations(ctx.config());
  const Roles roles(BuildContext{.obs_dim = obs_dim_, .n_actions = n_actions_,
                                 .config = &ctx.config(), .registry = &ctx.registry()});
  const int G = c_.group_size;
  std::vector<std::unique_ptr<envs::Env>> envs;
  for (int j = 0; j < G; ++j) envs.push_back(ctx.make_env());

  // The policy from the trial's torso: one head of logits with CleanRL's small policy-logit
  // init (layer_init std 0.01); its frozen copy is the KL term's reference.
  {
    rng::Generator init_rng = ctx.stream(Stream::init);
    policy_ = roles.make<Torso>()->feedforward(
        NetRequest{.obs_shape = envs[0]->observation_space().shape,
                   .heads = {{.out = n_actions_, .gain = 0.01}},
                   .where = roles.find<Torso>()->where},
        init_rng);
  }
  reference_ = policy_->clone();
  adams_.clear();
  params_ = policy_->groups(false);
  grads_ = policy_->groups(true);
  for (const auto& g : params_)
    adams_.emplace_back(static_cast<nn::Index>(g.size()), nn::AdamConfig{.lr = c_.lr});

  temperature_ = roles.make<Temperature>();

  rng::Generator env_rng = ctx.stream(Stream::env);
  rng::Generator explore = ctx.stream(Stream::explore);
  rng::Generator minibatch_rng = ctx.stream(Stream::minibatch);
  const int cap = episode_cap(*envs[0]);

  TrialLog& log = ctx.log();
  Series& s_mean = log.series("group_mean_return");
  Series& s_max = log.series("group_max_return");
  Series& s_min = log.series("group_min_return");
  Series& s_std = log.series("reward_std");
  Series& s_adv = log.series("mean_abs_adv");
  Series& s_tau = log.series("tau");
  Series& s_sig = log.series("signal");
  Series& s_steps = log.series("env_steps");
  Series& s_ret = log.series("return");
  Series& s_true = log.series("true_return");
  Series& s_len = log.series("length");

  // Per-episode trajectories, gathered into obs_/actions_/... after the group finishes.
  std::vector<std::vector<float>> ep_obs(G);
  std::vector<std::vector<int>> ep_act(G);
  std::vector<std::vector<float>> ep_logp(G);
  std::vector<double> returns(G), true_returns(G);
  std::vector<std::vector<float>> cur_obs(G, std::vector<float>(obs_dim_));
  std::vector<int> live;
  nn::Matrix<float> batch_obs(obs_dim_, G);
  nn::Vector<float> lp(n_actions_);

  std::int64_t env_steps = 0;
  for (std::int64_t iter = 0; iter < n_iter; ++iter) {
    temperature_->set_progress(static_cast<double>(iter) / static_cast<double>(n_iter));
    const double tau = temperature_->tau();
    check_finite(tau, "tau", iter);
    const float ftau = static_cast<float>(tau);

    // Reset the group. Seeds come from the env stream alone (paired across variants).
    const std::uint64_t shared_seed = static_cast<std::uint64_t>(env_rng.integers(0, 1LL << 31));
    live.clear();
    for (int j = 0; j < G; ++j) {
      const std::uint64_t seed = c_.shared_start
                                     ? shared_seed
                                     : static_cast<std::uint64_t>(env_rng.integers(0, 1LL << 31));
      envs[j]->reset(seed, cur_obs[j]);
      ep_obs[j].clear();
      ep_act[j].clear();
      ep_logp[j].clear();
      returns[j] = true_returns[j] = 0;
      live.push_back(j);
    }
    // Step the live episodes in lockstep; draws in episode order.
    while (!live.empty()) {
      const Eigen::Index nl = static_cast<Eigen::Index>(live.size());
      for (Eigen::Index k = 0; k < nl; ++k)
        batch_obs.col(k) = Eigen::Map<const nn::Vector<float>>(cur_obs[live[k]].data(), obs_dim_);
      policy_->forward(batch_obs.leftCols(nl));
      const auto& logits = policy_->out(0);
      std::size_t w = 0;
      for (Eigen::Index k = 0; k < nl; ++k) {
        const int j = live[static_cast<std::size_t>(k)];
        const int a = Cat::sample(logits.col(k), ftau, explore);
        Cat::log_probs(logits.col(k), ftau, lp);
        ep_obs[j].insert(ep_obs[j].end(), cur_obs[j].begin(), cur_obs[j].end());
        ep_act[j].push_back(a);
        ep_logp[j].push_back(lp[a]);
        envs::StepResult r = envs[j]->step(a, cur_obs[j]);
        ++env_steps;
        returns[j] += r.reward;
        true_returns[j] += r.true_reward;
        if (r.terminated || r.truncated || static_cast<int>(ep_act[j].size()) >= cap) {
          s_ret.add(static_cast<double>(env_steps), returns[j]);
          s_true.add(static_cast<double>(env_steps), true_returns[j]);
          s_len.add(static_cast<double>(env_steps), static_cast<double>(ep_act[j].size()));
        } else {
          live[w++] = j;
        }
      }
      live.resize(w);
    }

    // Group-relative advantages and the signals.
    std::vector<double> adv = group_advantages(returns);
    double mean = 0, mx = returns[0], mn = returns[0], mean_abs = 0;
    for (int j = 0; j < G; ++j) {
      mean += returns[j];
      mx = std::max(mx, returns[j]);
      mn = std::min(mn, returns[j]);
      mean_abs += std::abs(adv[j]);
    }
    mean /= G;
    mean_abs /= G;
    double var = 0;
    for (int j = 0; j < G; ++j) var += (returns[j] - mean) * (returns[j] - mean);
    const double reward_std = std::sqrt(var / G);

    // Gather the group's steps.
    std::size_t n = 0;
    for (int j = 0; j < G; ++j) n += ep_act[j].size();
    obs_.resize(obs_dim_, static_cast<Eigen::Index>(n));
    actions_.resize(n);
    logp_old_.resize(n);
    adv_.resize(n);
    std::size_t c = 0;
    for (int j = 0; j < G; ++j) {
      for (std::size_t t = 0; t < ep_act[j].size(); ++t, ++c) {
        obs_.col(static_cast<Eigen::Index>(c)) =
            Eigen::Map<const nn::Vector<float>>(ep_obs[j].data() + t * obs_dim_, obs_dim_);
        actions_[c] = ep_act[j][t];
        logp_old_[c] = ep_logp[j][t];
        adv_[c] = static_cast<float>(adv[j]);
      }
    }

    update(ctx, minibatch_rng, tau, iter);

    const double x = static_cast<double>(iter);
    s_mean.add(x, mean);
    s_max.add(x, mx);
    s_min.add(x, mn);
    s_std.add(x, reward_std);
    s_adv.add(x, mean_abs);
    s_tau.add(x, tau);
    s_steps.add(x, static_cast<double>(env_steps));
    // The tau of iteration i+1 comes from this group's signal.
    temperature_->observe(Signals{.reward_std = reward_std, .mean_abs_advantage = mean_abs});
    s_sig.add(x, temperature_->driven_by() ? temperature_->signal() : 0.0);
    if (!ctx.on_iteration(iter + 1, env_steps, *this)) break;
  }
  if (!all_finite(*policy_)) throw TrialFailure("grpo: non-finite policy parameter");
}

void GrpoAgent::update(TrialContext& ctx, rng::Generator& minibatch_rng, double tau,
                       std::int64_t iter) {
  const std::size_t n = actions_.size();
  const float ftau = static_cast<float>(tau);
  order_.resize(n);
  double kl_sum = 0, clip_sum = 0, loss_sum = 0;
  std::size_t count = 0;
  const std::size_t mb = static_cast<std::size_t>(c_.minibatch);
  // A group of equal returns (every CartPole episode at the cap, every MountainCar episode at
  // -200) has A = 0 for every step. Without the KL term the loss gradient is then exactly zero:
  // dloss/dlogp = -A * r = -0, and backward multiplies it through (a finite forward pass is
  // checked: loss_sum). The backward pass is skipped and Adam steps on zero gradients, which is
  // bit-identical (m + (1-b1)*(+-0) = m, v likewise; the clip sees norm 0) and keeps Adam's
  // momentum moving the parameters exactly as before. The forward pass stays: it feeds the logged
  // approx_kl, clip_frac and loss. Saves about 60% of such an iteration's update.
  bool zero_gradient = c_.beta == 0;
  for (std::size_t i = 0; i < n && zero_gradient; ++i) zero_gradient = adv_[i] == 0.0f;
  for (int epoch = 0; epoch < c_.epochs; ++epoch) {
    std::iota(order_.begin(), order_.end(), std::size_t{0});
    // Fisher-Yates from the minibatch stream (numpy's shuffle order is not needed here).
    rng::shuffle(std::span(order_), minibatch_rng);
    for (std::size_t start = 0; start < n; start += mb) {
      const std::size_t m = std::min(mb, n - start);
      const Eigen::Index em = static_cast<Eigen::Index>(m);
      mb_obs_.resize(obs_dim_, em);
      mb_actions_.resize(m);
      for (std::size_t i = 0; i < m; ++i) {
        const std::size_t s = order_[start + i];
        mb_obs_.col(static_cast<Eigen::Index>(i)) = obs_.col(static_cast<Eigen::Index>(s));
        mb_actions_[i] = actions_[s];
      }
      if (c_.beta > 0) {
        reference_->forward(mb_obs_);
        const auto& ref_logits = reference_->out(0);
        mb_logp_ref_.resize(m);
        Cat::log_prob(ref_logits, mb_actions_, ftau, mb_logp_ref_);
      }
      policy_->forward(mb_obs_);
      const auto& logits = policy_->out(0);
      mb_logp_.resize(m);
      mb_dlogp_.resize(m);
      Cat::log_prob(logits, mb_actions_, ftau, mb_logp_);
      for (std::size_t i = 0; i < m; ++i) {
        const std::size_t s = order_[start + i];
        double g = 0;
        double l = surrogate(mb_logp_[i], logp_old_[s], adv_[s], c_.clip, &g);
        if (c_.beta > 0) {
          double gk = 0;
          l += c_.beta * k3(mb_logp_[i], mb_logp_ref_[i], &gk);
          g += c_.beta * gk;
        }
        const double logratio = static_cast<double>(mb_logp_[i]) - logp_old_[s];
        const double ratio = std::exp(logratio);
        kl_sum += (ratio - 1.0) - logratio;  // CleanRL's approx_kl estimator
        clip_sum += std::abs(ratio - 1.0) > c_.clip ? 1.0 : 0.0;
        loss_sum += l;
        ++count;
        mb_dlogp_[i] = static_cast<float>(g / static_cast<double>(m));
      }
      policy_->zero_grad();
      if (!zero_gradient) {
        Cat::backward(logits, mb_actions_, ftau, mb_dlogp_, {}, dlogits_);
        const nn::Matrix<float>* const d[] = {&dlogits_};
        policy_->backward(d);
        nn::clip_grad_norm<float>(std::span(grads_), c_.max_grad_norm);
      }
      for (std::size_t g = 0; g < adams_.size(); ++g) adams_[g].step(params_[g], grads_[g]);
    }
  }
  const double x = static_cast<double>(iter);
  const double cnt = static_cast<double>(std::max<std::size_t>(count, 1));
  check_finite(loss_sum, "loss", iter);
  TrialLog& log = ctx.log();
  log.series("approx_kl").add(x, kl_sum / cnt);
  log.series("clip_frac").add(x, clip_sum / cnt);
  log.series("loss").add(x, loss_sum / cnt);
}

void register_grpo(ComponentRegistry& reg) {
  reg.add<Agent>(GrpoAgent::info(), [](const ParamSet& p, const BuildContext& b) {
    return std::make_unique<GrpoAgent>(GrpoAgent::Config::from(p), b);
  });
}

}  // namespace erts
