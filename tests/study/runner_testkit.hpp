// Test-only components for the runner, store and scheduler tests: a tiny env and a "probe"
// agent whose failure modes (NaN, throw, crash, hang, slowness) are set by its parameters,
// registered into local registries, and a StudySpec built by hand from them.
#pragma once
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "components/agents/agent.hpp"
#include "components/registry.hpp"
#include "core/error.hpp"
#include "envs/registry.hpp"
#include "study/runner.hpp"
#include "study/scheduler.hpp"
#include "study/study_spec.hpp"

namespace erts::testkit {

// Drift-v0: obs (x, v); action 0/1 pushes v down/up; reward 1 - |x|; terminated at |x| > 1.
class DriftEnv final : public envs::Env {
 public:
  explicit DriftEnv(int max_steps) {
    id_ = "Drift-v0";
    obs_space_.shape = {2};
    obs_space_.low = {-2, -2};
    obs_space_.high = {2, 2};
    act_space_.discrete = true;
    act_space_.n = 2;
    max_episode_steps_ = max_steps;
  }

 protected:
  void do_reset(rng::Generator& g, std::span<float> obs) override {
    x_ = g.uniform(-0.5, 0.5);
    v_ = g.uniform(-0.05, 0.05);
    obs[0] = static_cast<float>(x_);
    obs[1] = static_cast<float>(v_);
  }
  envs::StepResult do_step_discrete(int a, std::span<float> obs) override {
    v_ += a == 1 ? 0.01 : -0.01;
    x_ += v_;
    obs[0] = static_cast<float>(x_);
    obs[1] = static_cast<float>(v_);
    envs::StepResult r;
    r.reward = r.true_reward = 1.0 - std::abs(x_);
    r.terminated = std::abs(x_) > 1.0;
    return r;
  }

 private:
  double x_ = 0, v_ = 0;
};

class ProbeAgent final : public Agent {
 public:
  struct Config {
    double lr = 0.1;
    std::int64_t nan_at = -1;    // log a NaN loss at this env step
    std::int64_t throw_at = -1;  // throw std::runtime_error at this env step
    std::int64_t crash_at = -1;  // abort() the process at this env step
    bool hang = false;           // loop forever without calling the context
    bool nan_param = false;      // end with a NaN parameter
    double sleep_ms = 0;         // per env step, for tests that kill a run half-way
  };
  explicit ProbeAgent(Config c) : c_(c) {}

  void train(TrialContext& ctx) override {
    if (c_.hang) {
      volatile long spin = 0;
      for (;;) spin = spin + 1;
    }
    rng::Generator init = ctx.stream(Stream::init);
    for (auto& w : w_) w = init.uniform(-0.1, 0.1);
    auto env = ctx.make_env();
    rng::Generator env_seed = ctx.stream(Stream::env);
    rng::Generator explore = ctx.stream(Stream::explore);
    std::vector<float> obs(2);
    env->reset(static_cast<std::uint64_t>(env_seed.integers(0, std::int64_t{1} << 31)), obs);
    Series& ret = ctx.log().series("return");
    Series& loss = ctx.log().series("loss");
    double episode_return = 0;
    for (std::int64_t t = 1;; ++t) {
      if (t == c_.throw_at) throw std::runtime_error("probe: thrown at step " + std::to_string(t));
      if (t == c_.crash_at) std::abort();
      if (c_.sleep_ms > 0)
        std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(c_.sleep_ms));
      std::vector<float> before = obs;
      int a = act(obs, false, explore);
      envs::StepResult r = env->step(a, obs);
      episode_return += r.reward;
      double err = r.reward - q(before, a);
      for (int i = 0; i < 2; ++i) w_[static_cast<std::size_t>(2 * a + i)] += c_.lr * err * before[static_cast<std::size_t>(i)];
      w_[static_cast<std::size_t>(4 + a)] += c_.lr * err;
      if (t % 10 == 0) loss.add(double(t), t == c_.nan_at ? NAN : err * err);
      if (t == c_.nan_at && t % 10 != 0) loss.add(double(t), NAN);
      if (r.terminated || r.truncated) {
        ret.add(double(t), episode_return);
        episode_return = 0;
        env->reset(std::nullopt, obs);
      }
      if (!ctx.on_env_steps(t, *this)) break;
    }
    if (c_.nan_param) w_[0] = NAN;
  }

  int act(std::span<const float> obs, bool greedy, rng::Generator& g) override {
    double q0 = q(obs, 0), q1 = q(obs, 1);
    if (greedy) return q1 > q0 ? 1 : 0;
    double p1 = 1.0 / (1.0 + std::exp((q0 - q1) / 0.5));
    return g.random() < p1 ? 1 : 0;
  }

  std::vector<double> parameters() const override { return {w_.begin(), w_.end()}; }

 private:
  double q(std::span<const float> obs, int a) const {
    auto k = static_cast<std::size_t>(a);
    return w_[2 * k] * obs[0] + w_[2 * k + 1] * obs[1] + w_[4 + k];
  }
  Config c_;
  std::array<double, 6> w_{};
};

inline ParamSpec param(const std::string& name, ParamType type, const std::string& def) {
  ParamSpec p;
  p.name = name;
  p.type = type;
  p.def = def;
  return p;
}

inline const envs::EnvRegistry& env_registry() {
  static const envs::EnvRegistry reg = [] {
    envs::EnvRegistry r;
    r.add({"Drift-v0", "test-only drift env",
           {param("max_episode_steps", ParamType::Int, "50")},
           [](const ParamSet& p) {
             return std::make_unique<DriftEnv>(static_cast<int>(p.get_int("max_episode_steps")));
           },
           envs::actions(true)});
    return r;
  }();
  return reg;
}

inline const ComponentRegistry& component_registry() {
  static const ComponentRegistry reg = [] {
    ComponentRegistry r;
    ComponentInfo info;
    info.role = "agent";
    info.name = "probe";
    info.doc = "test-only agent";
    info.schema = {param("lr", ParamType::Double, "0.1"),
                   param("nan_at", ParamType::Int, "-1"),
                   param("throw_at", ParamType::Int, "-1"),
                   param("crash_at", ParamType::Int, "-1"),
                   param("hang", ParamType::Bool, "false"),
                   param("nan_param", ParamType::Bool, "false"),
                   param("sleep_ms", ParamType::Double, "0")};
    r.add<Agent>(info, [](const ParamSet& p, const BuildContext&) {
      ProbeAgent::Config c;
      c.lr = p.get_double("lr");
      c.nan_at = p.get_int("nan_at");
      c.throw_at = p.get_int("throw_at");
      c.crash_at = p.get_int("crash_at");
      c.hang = p.get_bool("hang");
      c.nan_param = p.get_bool("nan_param");
      c.sleep_ms = p.get_double("sleep_ms");
      return std::make_unique<ProbeAgent>(c);
    });
    return r;
  }();
  return reg;
}

inline study::Registries registries() { return {&component_registry(), &env_registry()}; }

// A cell: probe agent on Drift-v0 with `agent` and `budget` keys given as text. The canonical
// JSON holds every key as text, as study/manifest_validate.cpp writes it.
inline study::Cell make_cell(const std::string& label, std::map<std::string, std::string> agent,
                             std::map<std::string, std::string> budget) {
  study::Cell c;
  c.label = label;
  c.config["env"] = {"Drift-v0", "test", {}};
  c.config["agent"].type = "probe";
  c.config["agent"].where = "test";
  c.config["budget"].where = "test";
  c.canonical = {{"env", {{"id", "Drift-v0"}}}, {"agent", {{"type", "probe"}}},
                 {"budget", nlohmann::json::object()}};
  for (const auto& [k, v] : agent) {
    c.config["agent"].params[k] = {v, "test agent." + k};
    c.canonical["agent"][k] = v;
  }
  for (const auto& [k, v] : budget) {
    c.config["budget"].params[k] = {v, "test budget." + k};
    c.canonical["budget"][k] = v;
  }
  c.id = "cell-" + label;
  return c;
}

inline study::StudySpec make_spec(std::vector<study::Cell> cells, int seeds,
                                  std::int64_t eval_every = 100) {
  study::StudySpec s;
  s.name = "probe-study";
  s.title = "Probe study";
  s.manifest_path = "probe.yaml";
  s.manifest_text = "study: probe-study\n";
  s.cells = std::move(cells);
  for (int i = 0; i < seeds; ++i) s.seeds.push_back(static_cast<std::uint64_t>(i));
  s.eval.every = eval_every;
  s.eval.episodes = 3;
  nlohmann::json h = nlohmann::json::array();
  for (const auto& c : s.cells) h.push_back(c.id);
  s.manifest_hash = "hash-" + std::to_string(seeds) + "-" + h.dump();
  s.metrics = nlohmann::json::array({"peak(eval_return)"});
  s.report = nlohmann::json::object();
  return s;
}

// run_study into `dir` on `jobs` workers with the probe registries, progress discarded.
inline study::RunSummary run_quietly(const study::StudySpec& spec, const std::string& dir,
                                     int jobs = 2) {
  std::ostringstream sink;
  study::SchedulerOptions o;
  o.jobs = jobs;
  o.progress = &sink;
  o.terminal = false;
  return study::run_study(spec, dir, registries(), o);
}

}  // namespace erts::testkit
