// Design expansion (variants, grid, full_factorial, fractional_factorial, leave_one_out) and stable ids.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "core/error.hpp"
#include "study/canonical.hpp"
#include "study/design.hpp"
#include "tests/study/manifest_fixtures.hpp"

namespace erts::manifest_test {
namespace {

using study::Cell;
using study::StudySpec;

std::string manifest(const std::string& design, const std::string& seeds = "seeds: 2\n") {
  return std::string("study: d\n") + kBase + design + seeds;
}

std::vector<std::string> labels(const StudySpec& s) {
  std::vector<std::string> out;
  for (const auto& c : s.cells) out.push_back(c.label);
  return out;
}

const Cell& cell(const StudySpec& s, const std::string& label) {
  for (const auto& c : s.cells)
    if (c.label == label) return c;
  throw std::runtime_error("no cell " + label);
}

TEST(ManifestDesign, VariantsInOrder) {
  TempDir d;
  StudySpec s = load(d.write("m.yaml", manifest(R"Y(design:
  type: variants
  variants:
    "Fixed tau=0.1": {temperature: {type: fixed, tau: 0.1}}
    "Fixed tau=1.0": {temperature: {type: fixed, tau: 1.0}}
    "ERTS (kappa=0.5)": {temperature.kappa: 0.5}
    "ERTS (kappa=2.0)": ~
)Y")));
  EXPECT_EQ(labels(s), (std::vector<std::string>{"Fixed tau=0.1", "Fixed tau=1.0", "ERTS (kappa=0.5)",
                                                 "ERTS (kappa=2.0)"}));
  EXPECT_TRUE(s.cells[0].factors.empty());
  auto trials = s.trials();
  ASSERT_EQ(trials.size(), 8u);
  EXPECT_EQ(trials[0].cell, &s.cells[0]);  // cell-major
  EXPECT_EQ(trials[1].seed, 1u);
  EXPECT_EQ(trials[2].cell, &s.cells[1]);
  std::set<std::string> ids;
  for (const auto& t : trials) ids.insert(t.id);
  EXPECT_EQ(ids.size(), 8u);
}

TEST(ManifestDesign, GridShortAndLongForms) {
  TempDir d;
  StudySpec s = load(d.write("m.yaml", manifest(R"Y(design:
  type: grid
  factors:
    temperature.kappa: [0.1, 0.5, 2]
    env:
      levels:
        cartpole: {}
        mountaincar: {env: {id: MountainCar-v0}}
)Y")));
  ASSERT_EQ(s.cells.size(), 6u);
  EXPECT_EQ(labels(s), (std::vector<std::string>{
                           "temperature.kappa=0.1,env=cartpole", "temperature.kappa=0.1,env=mountaincar",
                           "temperature.kappa=0.5,env=cartpole", "temperature.kappa=0.5,env=mountaincar",
                           "temperature.kappa=2,env=cartpole", "temperature.kappa=2,env=mountaincar"}));
  const Cell& c = cell(s, "temperature.kappa=0.5,env=mountaincar");
  EXPECT_EQ(c.factors, (std::map<std::string, std::string>{{"temperature.kappa", "0.5"}, {"env", "mountaincar"}}));
  EXPECT_EQ(c.config.at("temperature").params.at("kappa").text, "0.5");
  EXPECT_EQ(c.config.at("env").type, "MountainCar-v0");
  EXPECT_EQ(s.trials().size(), 12u);
}

TEST(ManifestDesign, FullFactorialIsTheProduct) {
  TempDir d;
  StudySpec s = load(d.write("m.yaml", manifest(R"Y(design:
  type: full_factorial
  factors:
    replay:
      levels: {uniform: {}, prioritized: {replay: {type: prioritized, alpha: 0.6}}}
    torso.width: [32, 64]
    agent.lr: [1e-3, 3e-4]
)Y")));
  ASSERT_EQ(s.cells.size(), 8u);
  EXPECT_EQ(s.cells.front().label, "replay=uniform,torso.width=32,agent.lr=1e-3");
  EXPECT_EQ(s.cells.back().label, "replay=prioritized,torso.width=64,agent.lr=3e-4");
  EXPECT_EQ(s.cells.back().config.at("replay").type, "prioritized");
  EXPECT_EQ(s.cells.back().config.at("torso").params.at("width").text, "64");
}

TEST(ManifestDesign, LeaveOneOutIsBasePlusOnePerFactor) {
  TempDir d;
  StudySpec s = load(d.write("m.yaml", manifest(R"Y(design:
  type: leave_one_out
  factors:
    adaptive_tau: {off: {temperature: {type: fixed, tau: 1.0}}}
    replay: {off: {replay.capacity: 1}}
    deep: {off: {torso.depth: 1}}
)Y")));
  EXPECT_EQ(labels(s), (std::vector<std::string>{"full", "adaptive_tau=off", "replay=off", "deep=off"}));
  EXPECT_EQ(s.cells[0].factors,
            (std::map<std::string, std::string>{{"adaptive_tau", "on"}, {"replay", "on"}, {"deep", "on"}}));
  EXPECT_EQ(s.cells[2].factors,
            (std::map<std::string, std::string>{{"adaptive_tau", "on"}, {"replay", "off"}, {"deep", "on"}}));
  EXPECT_EQ(s.cells[0].config.at("temperature").type, "erts");
  EXPECT_EQ(s.cells[1].config.at("temperature").type, "fixed");
  EXPECT_EQ(s.cells[1].config.at("replay").params.at("capacity").text, "10000");  // others untouched
  EXPECT_EQ(s.cells[2].config.at("replay").params.at("capacity").text, "1");
  EXPECT_EQ(s.cells[3].config.at("torso").params.at("depth").text, "1");
}

// A level whose meaning depends on another factor's choice (Table 4's "small network" is
// torso.hidden for the LSTM, torso.width for the MLP): conditional overrides apply after every
// plain override of the cell, whatever the factors' order.
TEST(ManifestDesign, ConditionalOverridesFollowTheCellsOtherChoices) {
  TempDir d;
  StudySpec s = load(d.write("m.yaml", manifest(R"Y(design:
  type: full_factorial
  factors:
    small:
      levels:
        "no": null
        "yes": [{when: {temperature.type: erts}, set: {torso.width: 16}},
                {when: {temperature.type: fixed}, set: {torso.width: 8, torso.depth: 1}},
                {set: {replay.capacity: 500}}]
    adaptive:
      levels:
        "on": null
        "off": {temperature: {type: fixed, tau: 1.0}}
)Y")));
  ASSERT_EQ(s.cells.size(), 4u);
  auto width = [&](const std::string& l) { return cell(s, l).config.at("torso").params.at("width").text; };
  auto param = [&](const std::string& l, const char* role, const char* key) {
    return cell(s, l).config.at(role).params.at(key).text;
  };
  EXPECT_EQ(width("small=no,adaptive=on"), "64");
  EXPECT_EQ(width("small=no,adaptive=off"), "64");
  EXPECT_EQ(width("small=yes,adaptive=on"), "16");   // erts: the first item
  EXPECT_EQ(width("small=yes,adaptive=off"), "8");   // the later factor's type counts
  EXPECT_EQ(param("small=yes,adaptive=off", "torso", "depth"), "1");
  EXPECT_EQ(param("small=yes,adaptive=on", "torso", "depth"), "2");
  EXPECT_EQ(param("small=yes,adaptive=on", "replay", "capacity"), "500");  // no when: always
  EXPECT_EQ(param("small=no,adaptive=on", "replay", "capacity"), "10000");
  // The same override on a leave_one_out factor and as a variant.
  StudySpec v = load(d.write("v.yaml", manifest(R"Y(design:
  type: variants
  variants:
    base: ~
    small: [{when: {torso.type: mlp}, set: {torso.width: 32}}]
)Y")));
  EXPECT_EQ(cell(v, "small").config.at("torso").params.at("width").text, "32");
}

TEST(ManifestDesign, ConditionalOverrideErrorsNameTheLevel) {
  TempDir d;
  auto error_of = [&](const std::string& design) -> std::string {
    try {
      load(d.write("e.yaml", manifest(design)));
    } catch (const BadInput& e) {
      return e.what();
    }
    return "";
  };
  std::string e = error_of(R"Y(design:
  type: leave_one_out
  factors:
    small: {off: [{when: {torso.type: lstm}, set: {torso.hidden: 32}}]}
)Y");
  EXPECT_NE(e.find("e.yaml:12:18: factor 'small' off: no `when` of this conditional override matches the cell "
                   "(torso.type is 'mlp')"),
            std::string::npos)
      << e;
  e = error_of(R"Y(design:
  type: variants
  variants:
    small: [{when: {torso.type: mlp}, sett: {torso.width: 32}}]
)Y");
  EXPECT_NE(e.find("e.yaml:12:39: variant 'small': unknown key 'sett' in a conditional override"), std::string::npos)
      << e;
  e = error_of(R"Y(design:
  type: variants
  variants:
    small: [{when: {torso.type: mlp}}]
)Y");
  EXPECT_NE(e.find("variant 'small': a conditional override needs set: {path: value}"), std::string::npos) << e;
  e = error_of(R"Y(design:
  type: variants
  variants:
    small: [{when: {torso.width: [1, 2]}, set: {torso.width: 32}}]
)Y");
  EXPECT_NE(e.find("variant 'small': when 'torso.width': expected a single value"), std::string::npos) << e;
}

TEST(ManifestDesign, IdsIgnoreLabelsOrderAndSpelling) {
  TempDir d;
  StudySpec a = load(d.write("a.yaml", manifest(R"Y(design:
  type: variants
  variants:
    "Fixed": {temperature: {type: fixed, tau: 0.1}}
    "ERTS": {temperature.kappa: 0.5}
)Y")));
  // Renamed, reordered, spelled differently (nested vs dotted, 0.50 vs 0.5, defaults written
  // out), and from a differently named study.
  StudySpec b = load(d.write("b.yaml", std::string("study: other\n") + kBase + R"Y(design:
  type: variants
  variants:
    "ERTS kappa 0.5": {temperature: {kappa: 0.50, window: 100}}
    "tau 0.1": {temperature.type: fixed, temperature.tau: 1e-1}
seeds: [1, 0]
)Y"));
  EXPECT_EQ(a.cells[0].id, b.cells[1].id);
  EXPECT_EQ(a.cells[1].id, b.cells[0].id);
  EXPECT_NE(a.cells[0].id, a.cells[1].id);
  EXPECT_EQ(a.cells[0].id.size(), 16u);
  auto ta = a.trials(), tb = b.trials();
  // a: (Fixed, 0) (Fixed, 1) (ERTS, 0) (ERTS, 1); b: (ERTS, 1) (ERTS, 0) (Fixed, 1) (Fixed, 0)
  EXPECT_EQ(ta[0].id, tb[3].id);
  EXPECT_EQ(ta[1].id, tb[2].id);
  EXPECT_EQ(ta[2].id, tb[1].id);
  EXPECT_NE(ta[0].id, ta[1].id);
  // Pinned: the id of a fixed configuration must not drift between builds (stored results
  // are found by it). Changing the canonical form or the hash breaks every store.
  EXPECT_EQ(study::trial_id("0123456789abcdef", 3), study::hash_hex("0123456789abcdef/seed=3"));
  EXPECT_EQ(study::hash_hex(""), "efd01f60ba992926");  // computed independently (Python)
  EXPECT_EQ(study::hash_hex("a"), "82a2a958a9bece5b");
}

TEST(ManifestDesign, ExpansionErrors) {
  auto msg = [](const std::string& yaml) {
    try {
      study::expand_design(study::parse_yaml(yaml, "d.yaml"));
    } catch (const BadInput& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(msg("type: grid\nfactors: {a.b: [1, 1]}\n"), "d.yaml:2:20: factor 'a.b': duplicate level '1'");
  EXPECT_EQ(msg("type: grid\nfactors: {a.b: []}\n"), "d.yaml:2:16: factor 'a.b' has no levels");
  EXPECT_EQ(msg("type: variants\nfactors: {a: [1]}\n"),
            "d.yaml:2:1: design type variants takes 'type' and 'variants', not 'factors'");
  EXPECT_EQ(msg("variants: {a: {}}\n"),
            "d.yaml:1:1: design needs a type: variants | full_factorial | fractional_factorial | leave_one_out | grid");
  EXPECT_EQ(msg("type: grid\nfactors: {a: 3}\n"),
            "d.yaml:2:14: factor 'a': expected a list of values or {levels: {label: override}}, got '3'");
  EXPECT_EQ(msg("type: variants\nvariants: {a: 3}\n"),
            "d.yaml:2:15: variant 'a': expected a mapping of overrides (path: value) or a list of {when: ..., set: ...}, got '3'");
}

TEST(ManifestDesign, FractionalFactorialRunsTheGeneratedHalf) {
  TempDir d;
  // 2^(4-1), D = ABC (letters in listed order): 8 runs, D's level the +-1 product of A, B, C.
  StudySpec s = load(d.write("m.yaml", manifest(R"Y(design:
  type: fractional_factorial
  factors:
    agent.lr: [1e-3, 3e-4]
    torso.width: [32, 64]
    agent.batch: [32, 64]
    agent.target_update: [100, 500]
  generators: {D: ABC}
report:
  effects: {metrics: [peak(eval_return)], order: 1}
)Y")));
  ASSERT_EQ(s.cells.size(), 8u);
  EXPECT_EQ(s.cells.front().label, "agent.lr=1e-3,torso.width=32,agent.batch=32,agent.target_update=100");
  for (const Cell& c : s.cells) {
    const int sa = c.factors.at("agent.lr") == "3e-4" ? 1 : -1;
    const int sb = c.factors.at("torso.width") == "64" ? 1 : -1;
    const int sc = c.factors.at("agent.batch") == "64" ? 1 : -1;
    const int sd = c.factors.at("agent.target_update") == "500" ? 1 : -1;
    EXPECT_EQ(sd, sa * sb * sc) << c.label;
  }
  auto has = [&](const std::string& line) {
    return std::find(s.design_notes.begin(), s.design_notes.end(), line) != s.design_notes.end();
  };
  EXPECT_TRUE(has("design   fractional_factorial 2^(4-1) = 8 runs, resolution IV"));
  EXPECT_TRUE(has("generators D = ABC"));
  EXPECT_TRUE(has("defining relation I = ABCD"));
  EXPECT_TRUE(has("  A = BCD"));
  EXPECT_TRUE(has("  AB = CD"));
  EXPECT_TRUE(s.design_warnings.empty());
  // Factor names work in generators as well as letters.
  StudySpec named = load(d.write("n.yaml", manifest(R"Y(design:
  type: fractional_factorial
  factors:
    agent.lr: [1e-3, 3e-4]
    torso.width: [32, 64]
    agent.batch: [32, 64]
    agent.target_update: [100, 500]
  generators: {agent.target_update: [agent.lr, B, agent.batch]}
)Y")));
  ASSERT_EQ(named.cells.size(), 8u);
  for (std::size_t i = 0; i < 8; ++i) EXPECT_EQ(named.cells[i].id, s.cells[i].id);
}

TEST(ManifestDesign, FractionalAliasingTheReportNeedsIsAnErrorOrAWarning) {
  TempDir d;
  const std::string design = R"Y(design:
  type: fractional_factorial
  factors:
    agent.lr: [1e-3, 3e-4]
    torso.width: [32, 64]
    agent.batch: [32, 64]
    agent.target_update: [100, 500]
  generators: {D: ABC}
)Y";
  const std::string report = "report:\n  effects: {metrics: [peak(eval_return)], order: 2}\n";
  try {
    load(d.write("m.yaml", manifest(design + report)));
    ADD_FAILURE() << "expected an aliasing error";
  } catch (const BadInput& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("AB (agent.lr x torso.width) = CD (agent.batch x agent.target_update)"), std::string::npos) << m;
    EXPECT_NE(m.find("AC (agent.lr x agent.batch) = BD (torso.width x agent.target_update)"), std::string::npos) << m;
    EXPECT_NE(m.find("accept_aliasing"), std::string::npos) << m;
  }
  StudySpec s = load(d.write("a.yaml", manifest(design + "  accept_aliasing: true\n" + report)));
  ASSERT_EQ(s.design_warnings.size(), 1u);
  EXPECT_NE(s.design_warnings[0].find("BC (torso.width x agent.batch) = AD (agent.lr x agent.target_update)"), std::string::npos)
      << s.design_warnings[0];
}

TEST(ManifestDesign, FractionalErrors) {
  auto msg = [](const std::string& yaml) {
    try {
      study::expand_design(study::parse_yaml(yaml, "d.yaml"));
    } catch (const BadInput& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(msg("type: fractional_factorial\nfactors: {a: [1, 2, 3], b: [1, 2], c: [1, 2]}\ngenerators: {C: AB}\n")
                .find("needs exactly 2 levels"), std::string::npos);
  EXPECT_NE(msg("type: fractional_factorial\nfactors: {a: [1, 2], b: [1, 2], c: [1, 2]}\n").find("needs generators"),
            std::string::npos);
  EXPECT_NE(msg("type: fractional_factorial\nfactors: {a: [1, 2], b: [1, 2], c: [1, 2]}\ngenerators: {C: AZ}\n")
                .find("'Z' is neither a factor name nor a factor letter"), std::string::npos);
  EXPECT_EQ(msg("type: fractional_factorial\nfactors: {a: [1, 2], b: [1, 2], c: [1, 2], d: [1, 2]}\n"
                "generators: {D: ABC}\n"), "(no error)");
  EXPECT_NE(msg("type: fractional_factorial\nfactors: {a: [1, 2], b: [1, 2], c: [1, 2], d: [1, 2]}\n"
                "generators: {C: AB, D: AC, B: AD}\n").find("itself a generated factor"), std::string::npos);
}

}  // namespace
}  // namespace erts::manifest_test
