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
#include <map>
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
    case ParamType::IntList:
      for (std::int64_t v : {7, 1, 100})
        if (in_range(static_cast<double>(v))) return "[" + std::to_string(v) + ", " + std::to_string(v) + "]";
      return std::nullopt;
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
const char* kReinforce =
    "  env: {id: CartPole-v1}\n"
    "  agent: {type: reinforce, episodes: 2}\n"
    "  budget: {env_steps: 2000}\n";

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
      // reinforce: a torso left out is PyTorch's reinforce.py policy; one written is as written.
      {kReinforce, "  torso: {type: mlp, width: 128, depth: 1, activation: relu}\n", "  torso: {type: mlp}\n"},
      {kReinforce, "  temperature: {type: fixed, tau: 1.0}\n", "  temperature: {type: fixed, tau: 0.5}\n"},
  };
  int k = 0;
  for (const auto& c : cases) {
    const std::string omitted = trial_id(c.agent_base, std::to_string(k++));
    EXPECT_EQ(trial_id(std::string(c.agent_base) + c.same, std::to_string(k++)), omitted) << c.same;
    EXPECT_NE(trial_id(std::string(c.agent_base) + c.other, std::to_string(k++)), omitted) << c.other;
  }
}

// One trial of `base` trained through build/erts into dir/name: its trial id and digest.
std::pair<std::string, std::string> trained(const fs::path& dir, const std::string& name,
                                            const std::string& base) {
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
}

// Trained through build/erts: omitted and written out give one id and one digest; the value
// that used to share the id with them (relu, the torso schema's own default) another of each.
TEST(TrialId, TrialsThatShareAnIdTrainToTheSameDigest) {
  const fs::path dir = erts_test::fresh_dir("trial_id_digest");
  fs::create_directories(dir);
  auto run = [&](const std::string& name, const std::string& base) { return trained(dir, name, base); };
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

// Every agent's role defaults, read from its registration, written out in full: the same trial
// id and the same digest as the manifest that leaves them out. An agent that declares role
// defaults needs a base here, so a new one is covered by this test or fails it.
TEST(TrialId, EveryAgentsRoleDefaultsWrittenOutTrainToTheSameDigest) {
  const std::map<std::string, const char*> bases = {
      {"ppo", kPpo}, {"grpo", kGrpo}, {"reinforce", kReinforce}};
  const auto& reg = component_registry();
  const fs::path dir = erts_test::fresh_dir("trial_id_role_defaults");
  fs::create_directories(dir);
  auto run = [&](const std::string& name, const std::string& base) { return trained(dir, name, base); };
  int agents = 0;
  for (const std::string& agent : reg.names("agent")) {
    const ComponentInfo& info = reg.info("agent", agent);
    if (info.role_defaults.empty()) continue;
    ++agents;
    ASSERT_TRUE(bases.count(agent)) << "agent " << agent << " declares role defaults: give it a base here";
    std::string written = bases.at(agent);
    for (const auto& [role, d] : info.role_defaults) {
      written += "  " + role + ": {type: " + d.type;
      for (const auto& [k, v] : d.params) written += ", " + k + ": " + v;
      written += "}\n";
    }
    SCOPED_TRACE(agent + ", written out:\n" + written);
    const auto omitted = run(agent + "_omitted", bases.at(agent));
    EXPECT_EQ(run(agent + "_written", written), omitted);
  }
  EXPECT_GE(agents, 2);
  fs::remove_all(dir);
}

// A list parameter: "[120, 84]" from a manifest's sequence, its elements range-checked; a
// parameter left out of the id at its default (ppo's target_kl, torso mlp's widths) is absent
// from the canonical configuration whether it is omitted or written at its default, and present
// at any other value.
TEST(TrialId, ListParametersAndKeysAddedWithoutMovingOldIds) {
  const ComponentRegistry& reg = component_registry();
  const Schema& torso = reg.info("torso", "mlp").schema;
  const auto listed = ParamSet::parse(torso, {{"widths", {"[120, 84]", "m.yaml:3:4"}}}, "torso mlp");
  EXPECT_EQ(listed.get_int_list("widths"), (std::vector<std::int64_t>{120, 84}));
  EXPECT_EQ(listed.canonical().at("widths"), "[120,84]");
  EXPECT_FALSE(ParamSet::parse(torso, {}, "torso mlp").canonical().contains("widths"));
  EXPECT_FALSE(ParamSet::parse(torso, {{"widths", {"[]", "x"}}}, "torso mlp").canonical().contains("widths"));
  auto error = [&](const char* text) {
    try {
      ParamSet::parse(torso, {{"widths", {text, "m.yaml:3:4"}}}, "torso mlp");
    } catch (const BadInput& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(error("[120, x]").find("m.yaml:3:4: torso mlp.widths = '[120, x]': expected a list of integers"),
            std::string::npos);
  EXPECT_NE(error("[120, 0]").find("expected int list in >= 1"), std::string::npos) << error("[120, 0]");

  const Schema& ppo = reg.info("agent", "ppo").schema;
  EXPECT_FALSE(ParamSet::parse(ppo, {}, "agent ppo").canonical().contains("target_kl"));
  EXPECT_FALSE(ParamSet::parse(ppo, {{"target_kl", {"0.0", "x"}}}, "agent ppo").canonical().contains("target_kl"));
  EXPECT_EQ(ParamSet::parse(ppo, {{"target_kl", {"0.015", "x"}}}, "agent ppo").canonical().at("target_kl"),
            "0.014999999999999999");

  // Through a manifest: the sequence, the id, and both shapes of the torso refused together.
  const char* dqn =
      "  env: {id: CartPole-v1}\n  agent: {type: dqn}\n  replay: {type: uniform}\n"
      "  temperature: {type: fixed, tau: 1.0}\n  budget: {env_steps: 1000}\n";
  EXPECT_NE(trial_id(std::string(dqn) + "  torso: {type: mlp, widths: [120, 84]}\n", "w1"),
            trial_id(std::string(dqn) + "  torso: {type: mlp}\n", "w2"));
  EXPECT_EQ(trial_id(std::string(dqn) + "  torso: {type: mlp, widths: []}\n", "w3"),
            trial_id(std::string(dqn) + "  torso: {type: mlp}\n", "w4"));
  std::string with_kl = kPpo;
  with_kl.replace(with_kl.find("update_epochs: 2}"), 17, "update_epochs: 2, target_kl: 0}");
  EXPECT_EQ(trial_id(with_kl, "k1"), trial_id(kPpo, "k2"));
  try {
    trial_id(std::string(dqn) + "  torso: {type: mlp, width: 32, widths: [120, 84]}\n", "w5");
    ADD_FAILURE() << "widths beside width was accepted";
  } catch (const BadInput& e) {
    EXPECT_NE(std::string(e.what()).find("give either widths"), std::string::npos) << e.what();
  }
}

// Trained: dqn and ppo on a 120-84 torso, and ppo's target_kl stopping epochs early.
TEST(TrialId, WidthsAndTargetKlTrain) {
  const fs::path dir = erts_test::fresh_dir("widths_train");
  fs::create_directories(dir);
  const fs::path m = dir / "m.yaml";
  std::ofstream(m) << R"(study: widths
base:
  env: {id: CartPole-v1}
  agent: {type: ppo, num_envs: 2, num_steps: 64, num_minibatches: 2, update_epochs: 8}
  budget: {env_steps: 2048}
design:
  type: variants
  variants:
    "ppo": {}
    "ppo target_kl": {agent.target_kl: 0.00001}
    "ppo 120-84": {torso: {type: mlp, widths: [120, 84]}}
    "dqn 120-84": {agent: {type: dqn, learning_starts: 200}, torso: {type: mlp, widths: [120, 84]},
                   temperature: {type: fixed, tau: 1.0}, replay: {type: uniform}}
seeds: 1
eval: {every: 0}
metrics: [mean(return)]
)";
  const auto r = erts_test::run_erts("run " + erts_test::q(m.string()) + " --out " +
                                     erts_test::q((dir / "out").string()) + " --jobs 2");
  ASSERT_EQ(r.rc, 0) << r.err;
  std::map<std::string, erts::TrialResult> by_cell;
  for (auto& t : study::load_results((dir / "out").string()).trials) by_cell[t.cell] = t;
  ASSERT_EQ(by_cell.size(), 4u);
  for (const auto& [cell, t] : by_cell) EXPECT_EQ(t.status, "done") << cell << ": " << t.error;
  // 120-84: the parameter count of CleanRL dqn.py's Q-network on CartPole (4 -> 120 -> 84 -> 2).
  EXPECT_EQ(by_cell["dqn 120-84"].params.size(), (4u * 120 + 120) + (120u * 84 + 84) + (84u * 2 + 2));
  EXPECT_NE(by_cell["ppo 120-84"].digest, by_cell["ppo"].digest);
  const auto* run = by_cell["ppo target_kl"].log.find("update_epochs_run");
  ASSERT_NE(run, nullptr);
  EXPECT_EQ(by_cell["ppo"].log.find("update_epochs_run"), nullptr);
  bool stopped_early = false;
  for (double e : run->y) {
    EXPECT_GE(e, 1.0);
    EXPECT_LE(e, 8.0);
    stopped_early = stopped_early || e < 8.0;
  }
  EXPECT_TRUE(stopped_early);
  EXPECT_NE(by_cell["ppo target_kl"].digest, by_cell["ppo"].digest);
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
