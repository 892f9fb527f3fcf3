// load_study: the top-level keys, includes, the override rule and --set.
#include <gtest/gtest.h>

#include "core/error.hpp"
#include "tests/study/manifest_fixtures.hpp"

namespace erts::manifest_test {
namespace {

using study::Cell;
using study::StudySpec;

std::string manifest(const std::string& design, const std::string& extra = "seeds: 3\n") {
  return std::string("study: t\ntitle: \"A title\"\n") + kBase + design + extra;
}
const std::string kOneVariant = "design: {type: variants, variants: {only: {}}}\n";

const Cell& cell(const StudySpec& s, const std::string& label) {
  for (const auto& c : s.cells)
    if (c.label == label) return c;
  throw std::runtime_error("no cell " + label);
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const BadInput& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ManifestLoad, TopLevelKeys) {
  TempDir d;
  auto p = d.write("m.yaml", manifest(kOneVariant,
                                      "seeds: 4\n"
                                      "eval: {every: 250, episodes: 5, policy: greedy}\n"
                                      "metrics: [peak(eval_return), \"steps_to(eval_return > 200)\"]\n"
                                      "report: {tables: [{rows: variant, digits: 2, bold: true, note: \"3\"}]}\n"));
  StudySpec s = load(p);
  EXPECT_EQ(s.name, "t");
  EXPECT_EQ(s.title, "A title");
  EXPECT_EQ(s.manifest_path, p);
  EXPECT_NE(s.manifest_text.find("study: t"), std::string::npos);
  EXPECT_EQ(s.seeds, (std::vector<std::uint64_t>{0, 1, 2, 3}));
  EXPECT_EQ(s.eval.every, 250);
  EXPECT_EQ(s.eval.episodes, 5);
  EXPECT_TRUE(s.eval.greedy);
  EXPECT_EQ(s.metrics, nlohmann::json::parse(R"J(["peak(eval_return)", "steps_to(eval_return > 200)"])J"));
  EXPECT_EQ(s.report, nlohmann::json::parse(
                          R"({"tables": [{"rows": "variant", "digits": 2, "bold": true, "note": "3"}]})"));
  ASSERT_EQ(s.cells.size(), 1u);
  EXPECT_EQ(s.trials().size(), 4u);
  EXPECT_FALSE(s.manifest_hash.empty());
}

TEST(ManifestLoad, ConfigCarriesTypesWhereAndCanonicalDefaults) {
  TempDir d;
  auto p = d.write("m.yaml", manifest(kOneVariant));
  StudySpec s = load(p);
  const TrialConfig& c = s.cells[0].config;
  EXPECT_EQ(c.at("env").type, "CartPole-v1");
  EXPECT_EQ(c.at("agent").type, "dqn");
  EXPECT_EQ(c.at("budget").type, "");
  EXPECT_EQ(c.at("temperature").params.at("kappa").text, "2.0");
  // line 8 of the file (study, title, base, env, agent, torso, replay, temperature), 1-based.
  EXPECT_EQ(c.at("temperature").params.at("kappa").where, p + ":8:29");
  EXPECT_EQ(c.at("temperature").where, p + ":8:17");
  EXPECT_EQ(c.at("agent").params.count("batch"), 0u);  // raw params: only what was written
  const auto& j = s.cells[0].canonical;
  EXPECT_EQ(j["agent"]["batch"], "64");              // canonical: defaults filled in
  EXPECT_EQ(j["temperature"]["window"], "100");
  EXPECT_EQ(j["temperature"]["kappa"], "2");
  EXPECT_EQ(j["env"]["id"], "CartPole-v1");
  EXPECT_EQ(j["env"]["max_episode_steps"], "500");
}

TEST(ManifestLoad, SeedsListAndOverride) {
  TempDir d;
  auto p = d.write("m.yaml", manifest(kOneVariant, "seeds: [7, 3, 42]\n"));
  EXPECT_EQ(load(p).seeds, (std::vector<std::uint64_t>{7, 3, 42}));
  EXPECT_EQ(load(p, {}, 2).seeds, (std::vector<std::uint64_t>{0, 1}));
  EXPECT_NE(message_of([&] { load(p, {}, 0); }).find("--seeds 0: expected a count >= 1"),
            std::string::npos);
}

TEST(ManifestLoad, IncludesRelativeNestedAndOrdered) {
  TempDir d;
  d.write("defaults/agent.yaml",
          "base:\n  agent: {type: dqn, lr: 5e-4, batch: 32}\n  budget: {env_steps: 100}\n"
          "eval: {every: 100}\n");
  d.write("defaults/stack.yaml",
          "include: agent.yaml\n"  // relative to defaults/
          "base:\n  torso: mlp\n  replay: {type: uniform, capacity: 500}\n"
          "  temperature: {type: erts, kappa: 0.5}\n");
  auto p = d.write("studies/s.yaml",
                   "study: s\ninclude: [../defaults/stack.yaml]\n"
                   "base:\n  env: CartPole-v1\n  agent: {batch: 128}\n"
                   "eval: {episodes: 3}\n"
                   "design: {type: variants, variants: {v: {}}}\nseeds: 1\n");
  auto loaded = study::load_study_detailed(p, {}, std::nullopt, components(), envs());
  const auto& c = loaded.spec.cells[0].config;
  EXPECT_EQ(c.at("agent").params.at("lr").text, "5e-4");    // from the nested include
  EXPECT_EQ(c.at("agent").params.at("batch").text, "128");   // the including file wins
  EXPECT_EQ(c.at("replay").params.at("capacity").text, "500");
  EXPECT_EQ(c.at("torso").type, "mlp");
  EXPECT_EQ(c.at("env").type, "CartPole-v1");
  EXPECT_NE(c.at("agent").params.at("lr").where.find("defaults/agent.yaml:2:22"), std::string::npos);
  EXPECT_EQ(loaded.spec.eval.every, 100);  // eval merges key by key
  EXPECT_EQ(loaded.spec.eval.episodes, 3);
  ASSERT_EQ(loaded.includes.size(), 3u);
  EXPECT_NE(loaded.includes[0].find("agent.yaml"), std::string::npos);
  EXPECT_EQ(loaded.includes[2], p);
}

TEST(ManifestLoad, IncludeFallsBackToManifestsFolder) {
  TempDir d;
  d.write("manifests/defaults/dqn.yaml", std::string(kBase));
  auto p = d.write("manifests/paper/t1.yaml",
                   "study: t1\ninclude: [defaults/dqn.yaml]\n"
                   "design: {type: variants, variants: {v: {}}}\nseeds: 1\n");
  EXPECT_EQ(load(p).cells[0].config.at("agent").type, "dqn");
}

TEST(ManifestLoad, TypeChangeReplacesSubtreeSameTypeMerges) {
  TempDir d;
  auto p = d.write("m.yaml", manifest(R"Y(design:
  type: variants
  variants:
    fixed: {temperature: {type: fixed, tau: 0.1}}
    fixed_dotted: {temperature.type: fixed}
    merged: {temperature: {kappa: 0.5}}
    merged_same_type: {temperature: {type: erts, window: 10}}
    dotted: {temperature.kappa: 4}
    no_replay: {replay: null}
    shorthand: {replay: prioritized}
)Y"));
  StudySpec s = load(p);
  const auto& fixed = cell(s, "fixed").config.at("temperature");
  EXPECT_EQ(fixed.type, "fixed");
  EXPECT_EQ(fixed.params.size(), 1u);  // kappa, tau_min, tau_max dropped
  EXPECT_EQ(fixed.params.at("tau").text, "0.1");
  EXPECT_EQ(cell(s, "fixed_dotted").config.at("temperature").params.size(), 0u);
  const auto& merged = cell(s, "merged").config.at("temperature");
  EXPECT_EQ(merged.type, "erts");
  EXPECT_EQ(merged.params.at("kappa").text, "0.5");
  EXPECT_EQ(merged.params.at("tau_max").text, "2.0");  // kept from base
  const auto& same = cell(s, "merged_same_type").config.at("temperature");
  EXPECT_EQ(same.params.at("window").text, "10");
  EXPECT_EQ(same.params.at("kappa").text, "2.0");
  EXPECT_EQ(cell(s, "dotted").config.at("temperature").params.at("kappa").text, "4");
  EXPECT_EQ(cell(s, "no_replay").config.count("replay"), 0u);
  const auto& pr = cell(s, "shorthand").config.at("replay");
  EXPECT_EQ(pr.type, "prioritized");
  EXPECT_EQ(pr.params.size(), 0u);  // a new type: capacity from base is dropped
}

TEST(ManifestLoad, SetReachesEveryCellAndWinsOverVariants) {
  TempDir d;
  auto p = d.write("m.yaml", manifest(R"Y(design:
  type: variants
  variants:
    a: {agent.lr: 0.01}
    b: {temperature.kappa: 0.5}
)Y"));
  StudySpec s = load(p, {"agent.lr=3e-4", "budget.env_steps=2000"});
  for (const auto& c : s.cells) {
    EXPECT_EQ(c.config.at("agent").params.at("lr").text, "3e-4");
    EXPECT_EQ(c.config.at("agent").params.at("lr").where, "--set agent.lr");
    EXPECT_EQ(c.canonical["budget"]["env_steps"], "2000");
  }
  EXPECT_EQ(cell(s, "b").config.at("temperature").params.at("kappa").text, "0.5");
  // A YAML value, with the override rule: a new type replaces the subtree.
  StudySpec f = load(p, {"temperature={type: fixed, tau: 0.3}"});
  EXPECT_EQ(cell(f, "a").config.at("temperature").type, "fixed");
  EXPECT_EQ(cell(f, "a").config.at("temperature").params.at("tau").where, "--set temperature");
  // Bad --set input names the flag.
  EXPECT_NE(message_of([&] { load(p, {"agent.lrr=1"}); })
                .find("--set agent.lrr: unknown key 'lrr' for agent dqn (did you mean 'lr'?)"),
            std::string::npos);
  EXPECT_NE(message_of([&] { load(p, {"agent.lr"}); }).find("expected key=value"), std::string::npos);
  EXPECT_NE(message_of([&] { load(p, {"agent..lr=1"}); }).find("--set agent..lr: bad path"),
            std::string::npos);
  EXPECT_NE(message_of([&] { load(p, {"agent.lr=-1"}); }).find("--set agent.lr: agent dqn.lr = '-1'"),
            std::string::npos);
}

TEST(ManifestLoad, WallLimitIsReadButDoesNotChangeIds) {
  TempDir d;
  auto a = d.write("a.yaml", manifest(kOneVariant));
  StudySpec without = load(a);
  StudySpec with = load(a, {"budget.wall_s=60"});
  EXPECT_EQ(without.wall_s, 0);
  EXPECT_EQ(with.wall_s, 60);
  EXPECT_EQ(with.cells[0].id, without.cells[0].id);
  EXPECT_EQ(with.cells[0].canonical["budget"]["wall_s"], "60");
  StudySpec longer = load(a, {"budget.env_steps=20000"});
  EXPECT_NE(longer.cells[0].id, without.cells[0].id);
}

TEST(ManifestLoad, CompositionNeedsAndProvides) {
  TempDir d;
  auto p = d.write("m.yaml", manifest(R"Y(design:
  type: variants
  variants:
    grpo_reward_std: {agent: {type: grpo}, temperature.signal: reward_std}
)Y"));
  EXPECT_EQ(load(p).cells[0].config.at("agent").type, "grpo");
  auto q = d.write("q.yaml", manifest(R"Y(design:
  type: variants
  variants:
    dqn_reward_std: {temperature.signal: reward_std}
)Y"));
  std::string msg = message_of([&] { load(q); });
  EXPECT_NE(msg.find(q + ":8:17: temperature erts needs 'reward_std'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("agent dqn provides td_error"), std::string::npos) << msg;
}

TEST(ManifestLoad, ShapingGammaFollowsAgentGamma) {
  TempDir d;
  auto ok = d.write("ok.yaml", manifest(R"Y(design:
  type: variants
  variants:
    shaped: {env: {id: MountainCar-v0, reward_shaping: true, shaping_gamma: 0.99}}
    unshaped: {env: {id: MountainCar-v0, shaping_gamma: 0.5}}
)Y"));
  EXPECT_EQ(load(ok).cells.size(), 2u);
  // An agent gamma changed by --set without the env's shaping_gamma is caught too.
  std::string msg = message_of([&] { load(ok, {"agent.gamma=0.9"}); });
  EXPECT_NE(msg.find("shaping_gamma (0.99) must equal agent dqn.gamma (0.9, "), std::string::npos) << msg;
}

TEST(ManifestLoad, ReportJsonTypes) {
  study::Node n = study::parse_yaml("a: 1\nb: 1.5\nc: 'x'\nd: [true, \"1\", 1e-3]\ne: ~\nf: 1e4\n", "r");
  EXPECT_EQ(study::to_json(n),
            nlohmann::json::parse(R"({"a": 1, "b": 1.5, "c": "x", "d": [true, "1", 0.001], "e": null, "f": 10000.0})"));
}

// The YAML reader (libyaml events -> Node): nulls, quoting, places, anchors, and its errors.
TEST(ManifestYaml, NullsQuotingAndPlaces) {
  study::Node n = study::parse_yaml("a:\nb: ~\nc: null\nd: 'null'\ne: |\n  x\nf: !!str 1\ng: [1, 2]\n", "y");
  ASSERT_TRUE(n.is_map());
  EXPECT_TRUE(n.find("a")->is_null());
  EXPECT_EQ(n.find("a")->where, "y:1:1");  // an empty value is placed at its key
  EXPECT_TRUE(n.find("b")->is_null());
  EXPECT_TRUE(n.find("c")->is_null());
  EXPECT_TRUE(n.find("d")->is_scalar());
  EXPECT_TRUE(n.find("d")->quoted);
  EXPECT_EQ(n.find("d")->where, "y:4:4");
  EXPECT_EQ(n.find("e")->text, "x\n");
  EXPECT_TRUE(n.find("e")->quoted);
  EXPECT_FALSE(n.find("f")->quoted);  // an explicit tag: not the non-specific "!"
  EXPECT_EQ(n.find("f")->text, "1");
  EXPECT_EQ(n.find("g")->key_where, "y:8:1");  // after the two-line block scalar
}

TEST(ManifestYaml, AnchorsAliasesAndOnlyTheFirstDocument) {
  study::Node n = study::parse_yaml("base: &b {x: 1, y: [2, 3]}\ncopy: *b\nk: &k key\n*k : 4\n---\nz: 9\n", "y");
  ASSERT_TRUE(n.is_map());
  EXPECT_EQ(study::to_json(*n.find("copy")), nlohmann::json::parse(R"({"x": 1, "y": [2, 3]})"));
  ASSERT_NE(n.find("key"), nullptr);  // an aliased scalar as a key
  EXPECT_EQ(n.find("key")->text, "4");
  EXPECT_EQ(n.find("z"), nullptr);
  // A redefined anchor: an alias finds the latest definition before it.
  study::Node r = study::parse_yaml("a: &x 1\nb: &x 2\nc: *x\n", "y");
  EXPECT_EQ(r.find("c")->text, "2");
}

TEST(ManifestYaml, ErrorsNameThePlace) {
  auto msg = [](const std::string& text) { return message_of([&] { study::parse_yaml(text, "y"); }); };
  std::string m = msg("a: {b: 1\nc: 2\n");
  EXPECT_NE(m.find("y:2:2: YAML syntax error: while parsing a flow mapping: did not find expected ',' or '}'"),
            std::string::npos) << m;
  m = msg("a: *nope\n");
  EXPECT_NE(m.find("y:1:4: YAML syntax error: the alias *nope names no anchor defined before it"),
            std::string::npos) << m;
  m = msg("a: &s [1, *s]\n");
  EXPECT_NE(m.find("y:1:11: a YAML alias inside the value its anchor names"), std::string::npos) << m;
  m = msg("a: 1\na: 2\n");
  EXPECT_NE(m.find("y:2:1: duplicate key 'a' (first at y:1:1)"), std::string::npos) << m;
  m = msg("? [1]\n: 2\n");
  EXPECT_NE(m.find("a key must be a plain name, got a list"), std::string::npos) << m;
  // Nesting is bounded (a Node tree is freed recursively): a clear error, not a stack overflow.
  // (2,000 levels: libyaml scans a run of nested flow openers to its end before it returns the
  // first event, in time quadratic in its length: 0.03 s here, 3 s at 30,000.)
  m = msg(std::string(2000, '[') + std::string(2000, ']'));
  EXPECT_NE(m.find("YAML nested more than 512 levels deep"), std::string::npos) << m;
  // Not UTF-8: libyaml's own message, at the byte.
  m = msg("a: \xff\n");
  EXPECT_NE(m.find("YAML syntax error"), std::string::npos) << m;
}

TEST(ManifestLoad, NothingIsWritten) {
  TempDir d;
  auto p = d.write("m.yaml", manifest(kOneVariant));
  load(p);
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::recursive_directory_iterator(d.path())) ++n;
  EXPECT_EQ(n, 1u);
}

}  // namespace
}  // namespace erts::manifest_test
