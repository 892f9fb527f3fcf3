#include "components/agents/reinforce.hpp"

#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "components/nn/categorical.hpp"
#include "components/roles.hpp"
#include "components/torso/torso.hpp"
#include "core/budget.hpp"
#include "core/config_fields.hpp"
#include "core/error.hpp"

namespace erts {
namespace {

using Cat = nn::Categorical<float>;
using Config = ReinforceAgent::Config;

const std::vector<Param<Config>>& params() {
  static const std::vector<Param<Config>> p = {
      param(&Config::gamma, "gamma", "discount of the returns-to-go (PyTorch's reinforce.py)")
          .at_least(0.0)
          .at_most(1.0),
      param(&Config::lr, "lr", "Adam learning rate (PyTorch's reinforce.py)").above(0.0),
      param(&Config::episodes, "episodes",
            "episodes per update (PyTorch's reinforce.py: one)")
          .at_least(1),
      param(&Config::normalize, "normalize",
            "advantages are the returns-to-go standardised over the batch (PyTorch's "
            "reinforce.py); false: the returns-to-go themselves (Williams 1992, no baseline)"),
  };
  return p;
}

}  // namespace

Config ReinforceAgent::Config::from(const ParamSet& p) { return config_of(params(), p); }

ComponentInfo ReinforceAgent::info() {
  ComponentInfo i;
  i.role = "agent";
  i.name = "reinforce";
  i.doc = "REINFORCE: Monte Carlo policy gradient with a categorical policy softmax(logits/tau), "
          "no value function (Williams 1992; PyTorch's examples reinforce.py)";
  i.schema = schema_of(params());
  i.provides = [](const ParamSet&) {
    return std::vector<std::string>{std::string(signal_name(Signal::mean_abs_advantage))};
  };
  i.discount = ComponentInfo::Discount{.key = "gamma"};
  i.uses = {"torso", "temperature"};
  i.role_needs = {{std::string(RoleOf<Torso>::name), std::string(kFeedForwardTorso)},
                  {"env", std::string(envs::kDiscreteActions)}};
  i.role_defaults = {
      {"torso", {.type = "mlp",
                 .params = {{"width", "128"}, {"depth", "1"}, {"activation", "relu"}},
                 .source = "PyTorch's reinforce.py policy, without its dropout",
                 .when_written = false}},
      {"temperature", {.type = "fixed", .params = {{"tau", "1.0"}},
                       .source = "REINFORCE's own policy, softmax(logits)",
                       .when_written = false}},
  };
  return i;
}

std::vector<double> ReinforceAgent::returns_to_go(std::span<const double> rewards, double gamma) {
  std::vector<double> g(rewards.size());
  double next = 0;
  for (std::size_t t = rewards.size(); t-- > 0;) g[t] = next = rewards[t] + gamma * next;
  return g;
}

std::vector<double> ReinforceAgent::advantages(std::span<const double> returns, bool normalize) {
  std::vector<double> a(returns.begin(), returns.end());
  if (!normalize || a.empty()) return a;
  const double n = static_cast<double>(a.size());
  double mean = 0;
  for (double g : a) mean += g;
  mean /= n;
  double ss = 0;
  for (double g : a) ss += (g - mean) * (g - mean);
  // torch.Tensor.std (Bessel's correction); one step has no spread: its advantage is 0.
  const double std = a.size() > 1 ? std::sqrt(ss / (n - 1)) : 0.0;
  const double eps = std::numeric_limits<float>::epsilon();  // np.finfo(np.float32).eps
  for (double& g : a) g = (g - mean) / (std + eps);
  return a;
}

int ReinforceAgent::act(std::span<const float> obs, bool greedy, rng::Generator& g) {
  const auto& logits = policy_->single(0, obs);
  if (greedy) return Cat::argmax(logits);
  return Cat::sample(logits, static_cast<float>(temperature_->tau()), g);
}

std::vector<double> ReinforceAgent::parameters() const {
  return policy_ ? drawn_values(*policy_) : std::vector<double>{};
}

void ReinforceAgent::train(TrialContext& ctx) {
  const std::int64_t budget = parse_budget(ctx.config()).env_steps;
  if (budget <= 0)
    throw BadInput(ctx.config().at("agent").where +
                   ": agent reinforce needs budget.env_steps > 0 (it counts env steps)");
  std::unique_ptr<envs::Env> env = ctx.make_env();
  if (!env->action_space().discrete)
    throw BadInput(ctx.config().at("env").where + ": agent reinforce needs a Discrete action space (" +
                   ctx.config().at("env").type + " has a Box one)");
  const int cap = episode_cap(*env);
  const int obs_dim = env->observation_space().flat_size();
  const int n_actions = env->action_space().n;

  // The policy from the trial's torso: one head of logits with CleanRL's small policy-logit
  // init (layer_init std 0.01); the temperature.
  const Roles roles(BuildContext{.obs_dim = obs_dim, .n_actions = n_actions,
                                 .config = &ctx.config(), .registry = &ctx.registry()});
  {
    rng::Generator init = ctx.stream(Stream::init);
    policy_ = roles.make<Torso>()->feedforward(
        NetRequest{.obs_shape = env->observation_space().shape,
                   .heads = {{.out = n_actions, .gain = 0.01}},
                   .where = roles.find<Torso>()->where},
        init);
  }
  params_ = policy_->groups(false);
  grads_ = policy_->groups(true);
  adams_.clear();
  for (const auto& g : params_)
    adams_.emplace_back(static_cast<nn::Index>(g.size()), nn::AdamConfig{.lr = c_.lr});
  temperature_ = roles.make<Temperature>();

  rng::Generator env_rng = ctx.stream(Stream::env);
  rng::Generator explore = ctx.stream(Stream::explore);
  TrialLog& log = ctx.log();
  Series& s_ret = log.series("return");
  Series& s_true = log.series("true_return");
  Series& s_len = log.series("length");
  Series& s_tau = log.series("tau");
  Series& s_sig = log.series("signal");
  Series& s_loss = log.series("loss");

  std::vector<float> obs(static_cast<std::size_t>(obs_dim));
  // The first reset draws a Gymnasium-style int32 seed; later resets continue the env's own
  // generator (agent.hpp).
  env->reset(static_cast<std::uint64_t>(env_rng.integers(0, std::int64_t{1} << 31)), obs);
  std::vector<double> rewards, returns;
  std::int64_t t = 0;  // env steps so far
  bool running = true;
  while (running) {
    temperature_->set_progress(static_cast<double>(t) / static_cast<double>(budget));
    const double tau = temperature_->tau();
    if (!std::isfinite(tau) || tau <= 0) throw TrialFailure("reinforce: tau " + format_double(tau));
    const auto ftau = static_cast<float>(tau);

    // --- run the batch's episodes ---
    batch_obs_.clear();
    actions_.clear();
    returns.clear();
    for (int e = 0; e < c_.episodes && running; ++e) {
      rewards.clear();
      double ep_return = 0, ep_true_return = 0;
      for (bool done = false; !done && running;) {
        const int a = Cat::sample(policy_->single(0, obs), ftau, explore);
        batch_obs_.insert(batch_obs_.end(), obs.begin(), obs.end());
        actions_.push_back(a);
        const envs::StepResult r = env->step(a, obs);
        ++t;
        rewards.push_back(r.reward);
        ep_return += r.reward;
        ep_true_return += r.true_reward;
        done = r.terminated || r.truncated || static_cast<int>(rewards.size()) >= cap;
        if (done) {
          s_ret.add(static_cast<double>(t), ep_return);
          s_true.add(static_cast<double>(t), ep_true_return);
          s_len.add(static_cast<double>(t), static_cast<double>(rewards.size()));
          const std::vector<double> g = returns_to_go(rewards, c_.gamma);
          returns.insert(returns.end(), g.begin(), g.end());
          env->reset(std::nullopt, obs);
        }
        running = ctx.on_env_steps(t, *this);
      }
    }
    if (!running) break;  // the budget is spent: the batch (perhaps cut short) is not learned from

    // --- advantages, the signal, one update ---
    const std::size_t n = returns.size();
    const std::vector<double> adv = advantages(returns, c_.normalize);
    double mean = 0;
    for (double g : returns) mean += g;
    mean /= static_cast<double>(n);
    double spread = 0;
    for (double g : returns) spread += std::abs(g - mean);
    spread /= static_cast<double>(n);
    adv_.assign(adv.begin(), adv.end());
    const double l = update(ftau);
    if (!std::isfinite(l)) throw TrialFailure("reinforce: non-finite loss at env step " +
                                              std::to_string(t));
    const double x = static_cast<double>(t);
    s_tau.add(x, tau);
    s_loss.add(x, l);
    temperature_->observe(Signals{.mean_abs_advantage = spread});
    s_sig.add(x, temperature_->driven_by() ? temperature_->signal() : 0.0);
  }
  if (!all_finite(*policy_)) throw TrialFailure("reinforce: non-finite policy parameter");
}

double ReinforceAgent::update(float tau) {
  const std::size_t n = actions_.size();
  policy_->forward(Eigen::Map<const nn::Matrix<float>>(batch_obs_.data(), policy_->in(),
                                                       static_cast<Eigen::Index>(n)));
  const auto& logits = policy_->out(0);
  logp_.resize(n);
  dlogp_.resize(n);
  Cat::log_prob(logits, actions_, tau, logp_);
  const double l = loss<float>(logp_, adv_, c_.episodes, dlogp_);
  policy_->zero_grad();
  Cat::backward(logits, actions_, tau, dlogp_, {}, dlogits_);
  const nn::Matrix<float>* const d[] = {&dlogits_};
  policy_->backward(d);
  for (std::size_t g = 0; g < adams_.size(); ++g) adams_[g].step(params_[g], grads_[g]);
  return l;
}

void register_reinforce(ComponentRegistry& reg) {
  reg.add<Agent>(ReinforceAgent::info(), [](const ParamSet& p, const BuildContext&) {
    return std::make_unique<ReinforceAgent>(ReinforceAgent::Config::from(p));
  });
}

}  // namespace erts
