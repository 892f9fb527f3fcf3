#include "components/agents/ppo.hpp"

#include <algorithm>
#include <cmath>

#include "components/agents/ppo_actor_critic.hpp"
#include "components/agents/ppo_run.hpp"
#include "components/nn/categorical.hpp"
#include "components/nn/gaussian.hpp"
#include "components/torso/torso.hpp"
#include "core/config_fields.hpp"
#include "core/error.hpp"

namespace erts {
namespace {

using Cat = nn::Categorical<float>;
using Gau = nn::Gaussian<float>;
using Vec = nn::Vector<float>;


using Config = PpoAgent::Config;
const std::vector<Param<Config>>& params() {
  static const std::vector<Param<Config>> p = {
      param(&Config::num_envs, "num_envs",
            "envs stepped in turn in the trial's one thread; default: "
            "CleanRL ppo_continuous_action.py")
          .at_least(1),
      param(&Config::num_steps, "num_steps", "steps per env per rollout; default: CleanRL")
          .at_least(1),
      param(&Config::num_minibatches, "num_minibatches", "minibatches per epoch; default: CleanRL")
          .at_least(1),
      param(&Config::update_epochs, "update_epochs",
            "epochs per rollout (vanilla_pg sets its own); "
            "default: CleanRL")
          .at_least(1),
      param(&Config::lr, "lr", "Adam learning rate; default: CleanRL").above(0.0),
      param(&Config::anneal_lr, "anneal_lr",
            "anneal lr linearly to 0 over the budget; default: CleanRL"),
      param(&Config::adam_eps, "adam_eps", "Adam epsilon; default: CleanRL (torch's is 1e-8)")
          .above(0.0),
      param(&Config::max_grad_norm, "max_grad_norm", "global gradient-norm clip; default: CleanRL")
          .above(0.0),
      param(&Config::norm_adv, "norm_adv", "normalise advantages per minibatch; default: CleanRL"),
      param(&Config::vf_coef, "vf_coef", "value-loss coefficient; default: CleanRL").at_least(0.0),
      param(&Config::bootstrap_truncation, "bootstrap_truncation",
            "a time-limit truncation bootstraps from V(final observation) instead of "
            "ending the return (SB3; CleanRL treats it as terminal)")
          .departs("CleanRL's ppo.py and ppo_continuous_action.py: false (a time-limit "
                   "truncation ends the return as a termination does); set "
                   "agent.bootstrap_truncation: false to run CleanRL's algorithm"),
      param(&Config::replay_rollouts, "replay_rollouts",
            "K: rollouts kept for replay prioritized (1: the current one only)")
          .at_least(1),
      param(&Config::max_episodes, "max_episodes",
            "stop at the first iteration boundary once this many training episodes "
            "have ended (the paper's Table 4: 400); budget.env_steps stays the cap; "
            "0: no episode budget")
          .at_least(0),
      param(&Config::target_kl, "target_kl",
            "stop a rollout's epochs once the last minibatch's approx_kl exceeds it "
            "(CleanRL's --target-kl); default 0: off, as CleanRL's None")
          .at_least(0.0)
          .not_in_id_at_default(),
  };
  return p;
}
}  // namespace

Config PpoAgent::Config::from(const ParamSet& p) { return config_of(params(), p); }

ComponentInfo PpoAgent::info() {
  ComponentInfo i;
  i.role = "agent";
  i.name = "ppo";
  i.doc =
      "PPO (Schulman et al. 2017), CleanRL-style, composed from torso, objective, "
      "advantage, entropy, replay, normalize and temperature; discrete or continuous";
  i.schema = schema_of(params());
  i.provides = [](const ParamSet&) {
    return std::vector<std::string>{std::string(signal_name(Signal::td_error)),
                                    std::string(signal_name(Signal::mean_abs_advantage)), "per_state"};
  };
  i.uses = {"torso",     "objective",   "advantage",   "entropy",    "replay",
            "normalize", "temperature", "world_model", "uncertainty"};
  i.role_types = {{"replay", {"none", "prioritized"}}};
  i.role_defaults = {
      {"torso", {"mlp", {{"activation", "tanh"}}, "CleanRL ppo.py's tanh actor and critic"}},
      {"objective", {"ppo_clip", {}, "PPO's clipped surrogate, CleanRL ppo.py"}},
      {"advantage", {"gae", {}, "CleanRL ppo.py"}},
      {"entropy", {"none", {}, "CleanRL ppo_continuous_action.py's ent_coef 0"}},
      {"replay", {"none", {}, "on-policy PPO: the current rollout only"}},
  };
  i.check_roles = [](const ParamSet& p, const std::vector<RoleChoice>& roles)
      -> std::optional<RoleMisuse> {
    const std::int64_t n = p.get_int("num_envs"), t = p.get_int("num_steps"),
                       mb = p.get_int("num_minibatches");
    // A recurrent torso (one that provides kRecurrentTorso: lstm) trains on whole sequences.
    const RoleChoice* recurrent = nullptr;
    for (const auto& r : roles) {
      if (r.role != RoleOf<Torso>::name) continue;
      if (r.has(kRecurrentTorso))
        recurrent = &r;
      else if (!r.has(kFeedForwardTorso))
        return RoleMisuse{r.role,
                          "agent ppo cannot take torso " + r.type +
                              " (it takes a torso that provides feedforward or recurrent; " + r.type +
                              " provides " + describe_list(r.provides) + ": erts list components)",
                          ""};
    }
    if (recurrent && n % mb != 0)
      return RoleMisuse{"agent",
                        "agent ppo with torso " + recurrent->type + ": num_envs (" +
                            std::to_string(n) + ") must be a multiple of num_minibatches (" +
                            std::to_string(mb) + "): a minibatch is a group of whole env rollouts",
                        p.where("num_minibatches")};
    if (!recurrent && (n * t) % mb != 0)
      return RoleMisuse{"agent",
                        "agent ppo: num_envs x num_steps (" + std::to_string(n * t) +
                            ") must be a multiple of num_minibatches (" + std::to_string(mb) + ")",
                        p.where("num_minibatches")};
    return std::nullopt;
  };
  return i;
}

PpoAgent::PpoAgent(const Config& c, const BuildContext& b) : c_(c), b_(b) {}
PpoAgent::~PpoAgent() = default;

void PpoAgent::begin_episode() {
  if (!m_ || !m_->recurrent) return;
  for (auto& part : m_->eval_rstate) part.setZero();
}

int PpoAgent::act(std::span<const float> obs, bool greedy, rng::Generator& g) {
  if (!m_->discrete) throw std::logic_error("ppo: act() on a continuous action space");
  const Vec& logits = m_->eval_outputs(obs);
  if (greedy) return Cat::argmax(logits);
  return Cat::sample(logits, static_cast<float>(m_->tau_at(m_->eval_state())), g);
}

void PpoAgent::act_continuous(std::span<const float> obs, bool greedy, rng::Generator& g,
                              std::span<float> action) {
  Impl& m = *m_;
  if (m.discrete) throw std::logic_error("ppo: act_continuous() on a discrete action space");
  const Vec& mean = m.eval_outputs(obs);
  m.eval_act.resize(m.act_dim);
  if (greedy) {
    m.eval_act = mean;
  } else {
    const float lt = std::log(static_cast<float>(m.tau_at(m.eval_state())));
    m.eval_lse.resize(m.act_dim);
    for (int d = 0; d < m.act_dim; ++d) m.eval_lse[d] = m.log_std[static_cast<std::size_t>(d)] + lt;
    Gau::sample(mean, m.eval_lse, g, m.eval_act);
  }
  for (int d = 0; d < m.act_dim; ++d)
    action[static_cast<std::size_t>(d)] = std::clamp(m.eval_act[d], m.act_low[static_cast<std::size_t>(d)],
                                                     m.act_high[static_cast<std::size_t>(d)]);
}

std::vector<double> PpoAgent::parameters() const {
  std::vector<double> out;
  if (!m_) return out;
  auto add = [&](std::span<const float> s) { out.insert(out.end(), s.begin(), s.end()); };
  // (none when the trial failed before its network was built)
  if (m_->net)
    for (const auto& block : m_->net->drawn()) add(block);
  else if (m_->rnet)
    for (const auto& block : m_->rnet->drawn()) add(block);
  add(m_->log_std);
  if (m_->per_state) {
    const auto t = m_->per_state->parameters();
    out.insert(out.end(), t.begin(), t.end());
  }
  return out;
}

// CleanRL's loop: for each iteration, a rollout, its advantages, epochs of minibatch updates,
// the log; then the best policy and a checkpoint when one is due.
void PpoAgent::train(TrialContext& ctx) {
  m_ = std::make_unique<Impl>();
  ppo::PpoRun run(*this, c_, *m_, ctx);
  const std::int64_t start_iter = run.resume();
  run.start_clock();
  for (std::int64_t iter = start_iter; iter < run.n_iter; ++iter) {
    const ppo::Schedule s = run.schedule(iter);
    run.collect_rollout();
    const ppo::RolloutSignals sig = run.compute_advantages(iter);
    const ppo::UpdateStats up = run.update(s);
    run.log_iteration(iter, s, sig, up);
    run.ring.advance();
    // The best policy by rolling-50 training return, and the latest state when one is due.
    run.save_best();
    if (c_.max_episodes > 0 && run.episodes >= c_.max_episodes) break;
    if (run.can_ckpt && iter + 1 < run.n_iter && ctx.checkpoint_due()) run.save(iter + 1);
  }
  for (double p : parameters())
    if (!std::isfinite(p)) throw TrialFailure("ppo: non-finite parameter after training");
}

void register_ppo(ComponentRegistry& reg) {
  reg.add<Agent>(PpoAgent::info(), [](const ParamSet& p, const BuildContext& b) {
    return std::make_unique<PpoAgent>(PpoAgent::Config::from(p), b);
  });
}

}  // namespace erts
