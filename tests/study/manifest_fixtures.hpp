// Test-only registries for the manifest tests: components and envs with the real ones' names
// and parameter schemas (components/, envs/classic), but no behaviour, so that load_study is
// tested on its own. Factories are never called by load_study.
#pragma once
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "components/agents/agent.hpp"
#include "components/registry.hpp"
#include "components/temperature/tau_range.hpp"
#include "core/spec_builders.hpp"
#include "components/temperature/temperature.hpp"
#include "envs/registry.hpp"
#include "study/manifest.hpp"

namespace erts::manifest_test {

inline ComponentInfo info(std::string role, std::string name, Schema schema) {
  ComponentInfo i;
  i.role = std::move(role);
  i.name = std::move(name);
  i.doc = "test-only " + i.name;
  i.schema = std::move(schema);
  return i;
}

template <class T>
ComponentRegistry::Factory<T> never() {
  return [](const ParamSet&, const BuildContext&) -> std::unique_ptr<T> { return nullptr; };
}

inline const ComponentRegistry& components() {
  static const ComponentRegistry reg = [] {
    ComponentRegistry r;
    auto dqn = info("agent", "dqn",
                    {spec::real("gamma", "0.99", "discount").at_least(0.0).at_most(1.0),
                     spec::real("lr", "1e-3", "Adam step size").above(0.0),
                     spec::integer("batch", "64", "minibatch").at_least(1),
                     spec::integer("target_update", "500", "target period").at_least(1)});
    dqn.provides = [](const ParamSet&) { return std::vector<std::string>{"td_error"}; };
    dqn.discount = ComponentInfo::Discount{.key = "gamma"};
    r.add<Agent>(dqn, never<Agent>());
    auto grpo = info("agent", "grpo", {spec::real("gamma", "1.0", "discount").at_least(0.0),
                                       spec::integer("group", "8", "group size").at_least(2)});
    grpo.provides = [](const ParamSet&) {
      return std::vector<std::string>{"reward_std", "mean_abs_advantage"};
    };
    r.add<Agent>(grpo, never<Agent>());
    r.add<Temperature>(info("temperature", "fixed", {spec::real("tau", "1.0", "tau").above(0.0)}),
                       never<Temperature>());
    auto erts = info("temperature", "erts",
                     {spec::real("tau_min", "0.1", "lowest tau").above(0.0),
                      spec::real("tau_max", "2.0", "highest tau").above(0.0),
                      spec::real("kappa", "1.0", "signal scale").above(0.0),
                      spec::integer("window", "100", "signals averaged").at_least(1),
                      spec::choice("signal", "td_error",
                                   {"td_error", "reward_std", "mean_abs_advantage"}, "signal")});
    erts.needs = [](const ParamSet& p) { return std::vector<std::string>{p.get_string("signal")}; };
    // A rule between parameters is the component's own check, run by the loader.
    erts.check = [](const ParamSet& p) { check_tau_range(p, "temperature erts"); };
    r.add<Temperature>(erts, never<Temperature>());
    struct Torso {};
    r.add<Torso>(info("torso", "mlp", {spec::integer("width", "64", "units").at_least(1),
                                       spec::integer("depth", "2", "layers").at_least(1)}),
                 never<Torso>());
    struct Replay {};
    r.add<Replay>(info("replay", "uniform", {spec::integer("capacity", "10000", "size").at_least(1)}),
                  never<Replay>());
    r.add<Replay>(info("replay", "prioritized",
                       {spec::integer("capacity", "10000", "size").at_least(1),
                        spec::real("alpha", "0.6", "priority exponent").at_least(0.0)}),
                  never<Replay>());
    return r;
  }();
  return reg;
}

inline const envs::EnvRegistry& envs() {
  static const envs::EnvRegistry reg = [] {
    envs::EnvRegistry r;
    r.add({"CartPole-v1", "test-only", {spec::integer("max_episode_steps", "500", "cap").at_least(1)},
           [](const ParamSet&) -> std::unique_ptr<envs::Env> { return nullptr; }, envs::actions(true)});
    r.add({"Pendulum-v1", "test-only", {spec::integer("max_episode_steps", "200", "cap").at_least(1)},
           [](const ParamSet&) -> std::unique_ptr<envs::Env> { return nullptr; },
           envs::actions(false)});
    r.add({"MountainCar-v0", "test-only",
           {spec::integer("max_episode_steps", "200", "cap").at_least(1),
            spec::boolean("reward_shaping", "false", "potential-based shaping"),
            spec::real("shaping_scale", "100", "Phi scale").at_least(0.0),
            spec::real("shaping_gamma", "0.99", "must equal the agent's gamma").at_least(0.0)},
           [](const ParamSet&) -> std::unique_ptr<envs::Env> { return nullptr; }, envs::actions(true)});
    return r;
  }();
  return reg;
}

inline study::StudySpec load(const std::string& path, const std::vector<std::string>& sets = {},
                             std::optional<int> seeds = std::nullopt) {
  return study::load_study(path, sets, seeds, components(), envs());
}

// A fresh directory for one test's manifests, removed at the end.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("erts-manifest-" + std::to_string(rd()) + "-" + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string write(const std::string& rel, const std::string& text) const {
    auto p = path_ / rel;
    std::filesystem::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p.string();
  }

 private:
  std::filesystem::path path_;
};

// A complete DQN base, as manifests/defaults/dqn.yaml gives it.
inline const char* kBase = R"(base:
  env: {id: CartPole-v1}
  agent: {type: dqn, lr: 1e-3, gamma: 0.99}
  torso: {type: mlp, width: 64, depth: 2}
  replay: {type: uniform, capacity: 10000}
  temperature: {type: erts, kappa: 2.0, tau_min: 0.1, tau_max: 2.0}
  budget: {env_steps: 10000}
)";

}  // namespace erts::manifest_test
