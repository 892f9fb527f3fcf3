// A trial id names exactly what runs. Every setting's default is part of the canonical
// configuration, so that a manifest that omits a key and one that writes the value that would
// have been used resolve to the same configuration and id, and another value to another id:
// - every parameter of every registered component and env (the schema's defaults);
// - the agents' role defaults (ComponentInfo::role_defaults): a role left out, or a key of it
//   (ppo's and grpo's torso activation, tanh), is the agent's declared default;
// and trials that share an id train to the same digest.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "components/registry.hpp"
#include "core/error.hpp"
#include "envs/registry.hpp"
#include "study/manifest.hpp"
#include "tests/common/erts_process.hpp"

namespace {
namespace fs = std::filesystem;
using namespace erts;

// A value of `p` other than its default, within its range (nullopt if it has only one).
std::optional<std::string> another_value(const ParamSpec& p) {
  auto in_range = [&](double v) {
    if (p.lo && (v < *p.lo || (p.lo_open && v == *p.lo))) return false;
    if (p.hi && (v > *p.hi || (p.hi_open && v == *p.hi))) return false;
    return true;
  };
  switch (p.type) {
    case ParamType::Bool:
      return p.def == "true" ? "false" : "true";
    case ParamType::Enum:
      for (const auto& c : p.choices)
        if (c != p.def) return c;
      return std::nullopt;
    case ParamType::String:
      return p.def + "x";
    case ParamType::Int: {
      const auto d = parse_int(p.def).value_or(0);
      for (std::int64_t v : {d + 1, d - 1, d + 2})
        if (in_range(static_cast<double>(v))) return std::to_string(v);
      return std::nullopt;
    }
    case ParamType::Double: {
      const double d = parse_double(p.def).value_or(0.0);
      for (double v : {d * 0.5, d + 0.25, d - 0.25, d * 2, d + 1})
        if (v != d && in_range(v)) return format_double(v);
      return std::nullopt;
    }
  }
  return std::nullopt;
}

void expect_defaults_in_canonical(const std::string& owner, const Schema& schema) {
  RawParams base;  // the required parameters, at another legal value each
  for (const auto& p : schema)
    if (p.required) {
      const auto v = another_value(p);
      ASSERT_TRUE(v) << owner << "." << p.name;
      base[p.name] = {*v, "test"};
    }
  const auto omitted = ParamSet::parse(schema, base, owner).canonical();
  for (const auto& p : schema) {
    if (p.required) continue;
    RawParams set = base;
    set[p.name] = {p.def, "test"};
    EXPECT_EQ(ParamSet::parse(schema, set, owner).canonical(), omitted)
        << owner << "." << p.name << ": omitted vs its default " << p.def;
    if (const auto other = another_value(p)) {
      set[p.name] = {*other, "test"};
      EXPECT_NE(ParamSet::parse(schema, set, owner).canonical(), omitted)
          << owner << "." << p.name << " = " << *other << " vs its default " << p.def;
    }
  }
}

TEST(TrialId, EveryParameterOmittedOrSetToItsDefaultIsTheSameSetting) {
  const ComponentRegistry& reg = component_registry();
  std::size_t n = 0;
  for (const ComponentInfo* c : reg.all()) {
    expect_defaults_in_canonical(c->role + " " + c->name, c->schema);
    ++n;
  }
  for (const auto& id : envs::env_registry().ids()) {
    expect_defaults_in_canonical("env " + id, envs::env_registry().info(id).schema);
    ++n;
  }
  EXPECT_GT(n, 30u);
}

// The id of the one trial of a one-cell study whose base is `base` (YAML lines under base:).
std::string trial_id(const std::string& base, const std::string& tag) {
  const fs::path dir = erts_test::fresh_dir("trial_id_" + tag);
  fs::create_directories(dir);
  const fs::path m = dir / "m.yaml";
  std::ofstream(m) << "study: trial-id\nbase:\n" << base
                   << "design: {type: variants, variants: {only: {}}}\nseeds: 1\n"
                      "eval: {every: 0}\nmetrics: [final(episode_return)]\n";
  const auto spec = study::load_study(m.string());
  fs::remove_all(dir);
  return spec.trials().at(0).id;
}

const char* kPpo =
    "  env: {id: CartPole-v1}\n"
    "  agent: {type: ppo, num_envs: 2, num_steps: 64, num_minibatches: 2, update_epochs: 2}\n"
    "  budget: {env_steps: 1024}\n";
const char* kGrpo =
    "  env: {id: CartPole-v1}\n"
    "  agent: {type: grpo, group_size: 4, minibatch: 64}\n"
    "  temperature: {type: fixed, tau: 1.0}\n"
    "  budget: {iterations: 2}\n";

TEST(TrialId, ARoleLeftOutIsTheAgentsDeclaredDefault) {
  // Each: the role written as the default would give it (same id), and otherwise (another id).
  struct Case {
    const char* agent_base;
    const char* same;
    const char* other;
  };
  const Case cases[] = {
      {kPpo, "  torso: {type: mlp}\n", "  torso: {type: mlp, activation: relu}\n"},
      {kPpo, "  torso: {type: mlp, activation: tanh, width: 64, depth: 2}\n", "  torso: {type: mlp, width: 32}\n"},
      {kPpo, "  objective: {type: ppo_clip}\n", "  objective: {type: ppo_clip, clip: 0.3}\n"},
      {kPpo, "  objective: {type: ppo_clip, clip: 0.2, clip_value: true}\n", "  objective: {type: vanilla_pg}\n"},
      {kPpo, "  advantage: {type: gae, gamma: 0.99, lambda: 0.95}\n", "  advantage: {type: monte_carlo}\n"},
      {kPpo, "  entropy: {type: none}\n", "  entropy: {type: fixed}\n"},
      {kPpo, "  replay: {type: none}\n", "  replay: {type: prioritized}\n"},
      // grpo: a torso left out is mlp with tanh; one written is as written (its schema's relu).
      {kGrpo, "  torso: {type: mlp, activation: tanh}\n", "  torso: {type: mlp}\n"},
      {kGrpo, "  torso: {type: mlp, activation: tanh, width: 64}\n", "  torso: {type: mlp, depth: 1}\n"},
  };
  int k = 0;
  for (const auto& c : cases) {
    const std::string omitted = trial_id(c.agent_base, std::to_string(k++));
    EXPECT_EQ(trial_id(std::string(c.agent_base) + c.same, std::to_string(k++)), omitted) << c.same;
    EXPECT_NE(trial_id(std::string(c.agent_base) + c.other, std::to_string(k++)), omitted) << c.other;
  }
}

// Trained through build/erts: omitted and written out give one id and one digest; the value
// that used to share the id with them (relu, the torso schema's own default) another of each.
TEST(TrialId, TrialsThatShareAnIdTrainToTheSameDigest) {
  const fs::path dir = erts_test::fresh_dir("trial_id_digest");
  fs::create_directories(dir);
  auto run = [&](const std::string& name, const std::string& base) {
    const fs::path m = dir / (name + ".yaml");
    std::ofstream(m) << "study: trial-id\nbase:\n" << base
                     << "design: {type: variants, variants: {only: {}}}\nseeds: 1\n"
                        "eval: {every: 0}\nmetrics: [final(episode_return)]\n";
    const auto r = erts_test::run_erts("run " + erts_test::q(m.string()) + " --out " +
                                       erts_test::q((dir / name).string()) + " --jobs 1");
    EXPECT_EQ(r.rc, 0) << r.err;
    const auto t = study::load_results((dir / name).string()).trials;
    EXPECT_EQ(t.size(), 1u);
    return t.empty() ? std::pair<std::string, std::string>{} : std::pair{t[0].trial_id, t[0].digest};
  };
  for (const char* base : {kPpo, kGrpo}) {
    const bool ppo = base == kPpo;
    const auto omitted = run("omitted", base);
    const auto mlp = run("mlp", std::string(base) + "  torso: {type: mlp}\n");
    const auto tanh = run("tanh", std::string(base) + "  torso: {type: mlp, activation: tanh}\n");
    const auto relu = run("relu", std::string(base) + "  torso: {type: mlp, activation: relu}\n");
    if (ppo) {
      EXPECT_EQ(mlp, omitted);  // ppo: torso mlp is tanh however it is written
    } else {
      EXPECT_EQ(mlp, relu);  // grpo: a torso written is as written (relu, the schema's default)
    }
    EXPECT_EQ(tanh, omitted);
    EXPECT_NE(relu.first, omitted.first);
    EXPECT_NE(relu.second, omitted.second);
    for (const char* d : {"omitted", "mlp", "tanh", "relu"}) fs::remove_all(dir / d);
  }
  fs::remove_all(dir);
}

// `erts list components` and `erts explain` say what the agents give a role left out.
TEST(TrialId, RoleDefaultsAreListedAndExplained) {
  const auto list = erts_test::run_erts("list components");
  ASSERT_EQ(list.rc, 0) << list.err;
  EXPECT_NE(list.out.find("default torso: mlp, activation tanh (CleanRL ppo.py's tanh actor and critic)"),
            std::string::npos) << list.out;
  const fs::path dir = erts_test::fresh_dir("trial_id_explain");
  fs::create_directories(dir);
  std::ofstream(dir / "m.yaml") << "study: trial-id\nbase:\n" << kPpo
                                << "design: {type: variants, variants: {only: {}}}\nseeds: 1\n"
                                   "eval: {every: 0}\nmetrics: [final(episode_return)]\n";
  const auto ex = erts_test::run_erts("explain " + erts_test::q((dir / "m.yaml").string()));
  ASSERT_EQ(ex.rc, 0) << ex.err;
  EXPECT_NE(ex.out.find("agent ppo: torso mlp, activation tanh"), std::string::npos) << ex.out;
  fs::remove_all(dir);
}

}  // namespace
