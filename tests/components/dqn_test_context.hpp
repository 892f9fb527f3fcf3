// A minimal TrialContext for agent tests: CartPole (or any classic env) from a local
// envs::EnvRegistry, streams as the runner derives them (child i of SeedSequence(seed)), and
// behaviour-policy evaluation every `eval_every` env steps (its own stream, as the runner).
#pragma once
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "components/agents/agent.hpp"
#include "envs/registry.hpp"
#include "envs/rng/seed_sequence.hpp"

namespace erts::testing {

inline const envs::EnvRegistry& classic_envs() {
  static const envs::EnvRegistry r = [] {
    envs::EnvRegistry e;
    envs::register_classic_envs(e);
    return e;
  }();
  return r;
}

// config from "role.key" -> text ("agent.type" sets the type).
inline TrialConfig make_config(const std::vector<std::pair<std::string, std::string>>& kv) {
  TrialConfig c;
  for (const auto& [path, text] : kv) {
    const auto dot = path.find('.');
    const std::string role = path.substr(0, dot), key = path.substr(dot + 1);
    ComponentConfig& cc = c[role];
    if (key == "type")
      cc.type = text;
    else
      cc.params[key] = {text, "test:" + path};
  }
  return c;
}

class TestContext final : public TrialContext {
 public:
  TestContext(TrialConfig config, std::uint64_t seed, std::int64_t budget,
              std::int64_t eval_every = 0, int eval_episodes = 10)
      : config_(std::move(config)), root_(seed), budget_(budget), eval_every_(eval_every),
        eval_episodes_(eval_episodes) {
    apply_role_defaults(config_, component_registry());  // as the runner does
  }

  const TrialConfig& config() const override { return config_; }
  const ComponentRegistry& registry() const override { return component_registry(); }
  std::unique_ptr<envs::Env> make_env() const override {
    const ComponentConfig& e = config_.at("env");
    return classic_envs().make(e.type, e.params, "test");
  }
  rng::Generator stream(Stream s) const override {
    return rng::Generator(root_.child(static_cast<std::uint32_t>(s)));
  }
  TrialLog& log() override { return log_; }
  bool on_env_steps(std::int64_t total, Agent& agent) override {
    calls_.push_back(total);
    if (hook) hook(total);
    if (eval_every_ > 0 && total % eval_every_ == 0) evaluate(total, agent);
    return total < budget_;
  }
  bool on_iteration(std::int64_t, std::int64_t total, Agent&) override { return total < budget_; }

  const std::vector<std::int64_t>& calls() const { return calls_; }
  std::function<void(std::int64_t)> hook;  // called on every on_env_steps

 private:
  void evaluate(std::int64_t total, Agent& agent) {
    if (!eval_env_) {
      eval_env_ = make_env();
      eval_gen_.emplace(stream(Stream::eval));
      eval_obs_.assign(static_cast<std::size_t>(eval_env_->observation_space().flat_size()), 0.f);
    }
    double sum = 0;
    for (int ep = 0; ep < eval_episodes_; ++ep) {
      std::optional<std::uint64_t> seed;
      if (!eval_seeded_) {
        seed = static_cast<std::uint64_t>(eval_gen_->integers(0, std::int64_t{1} << 31));
        eval_seeded_ = true;
      }
      eval_env_->reset(seed, eval_obs_);
      for (;;) {
        const envs::StepResult r = eval_env_->step(agent.act(eval_obs_, false, *eval_gen_), eval_obs_);
        sum += r.true_reward;
        if (r.terminated || r.truncated) break;
      }
    }
    log_.series("eval_return").add(static_cast<double>(total), sum / eval_episodes_);
  }

  TrialConfig config_;
  rng::SeedSequence root_;
  std::int64_t budget_, eval_every_;
  int eval_episodes_;
  TrialLog log_;
  std::vector<std::int64_t> calls_;
  std::unique_ptr<envs::Env> eval_env_;
  std::optional<rng::Generator> eval_gen_;
  std::vector<float> eval_obs_;
  bool eval_seeded_ = false;
};

// The dqn defaults of manifests/defaults/dqn.yaml on CartPole-v1, with `extra` on top.
inline TrialConfig cartpole_dqn(std::int64_t budget,
                                std::vector<std::pair<std::string, std::string>> extra = {}) {
  std::vector<std::pair<std::string, std::string>> kv = {
      {"env.type", "CartPole-v1"},   {"agent.type", "dqn"},
      {"torso.type", "mlp"},         {"replay.type", "uniform"},
      {"temperature.type", "fixed"}, {"temperature.tau", "1.0"},
      {"budget.env_steps", std::to_string(budget)}};
  for (auto& e : extra) {
    // a new type for a role drops that role's earlier keys (the manifest override rule)
    if (e.first.size() > 5 && e.first.ends_with(".type")) {
      const std::string role = e.first.substr(0, e.first.size() - 5);
      std::erase_if(kv, [&](const auto& p) { return p.first.starts_with(role + "."); });
    }
    kv.push_back(e);
  }
  return make_config(kv);
}

// Trains the trial's agent on a TestContext (no evaluation; `budget`: the context's env-step
// budget, which dqn reads) and returns its digest; the log is copied to *out when given. Shared
// by the ppo, erts_per_state and torso tests.
inline std::string train_digest(const TrialConfig& cfg, std::uint64_t seed, TrialLog* out = nullptr,
                                std::int64_t budget = 1 << 30) {
  const auto& reg = component_registry();
  TestContext ctx(cfg, seed, budget);
  auto probe = ctx.make_env();
  BuildContext b{.obs_dim = probe->observation_space().flat_size(),
                 .n_actions = probe->action_space().discrete ? probe->action_space().n : 0,
                 .action_dim = probe->action_space().discrete ? 0 : probe->action_space().flat_size(),
                 .config = &ctx.config()};
  auto agent = reg.make<Agent>("agent", cfg.at("agent"), b);
  agent->train(ctx);
  if (out) *out = ctx.log();
  return trial_digest(ctx.log(), agent->parameters());
}

}  // namespace erts::testing
