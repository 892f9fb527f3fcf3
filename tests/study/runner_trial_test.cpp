// run_trial: determinism, the evaluation schedule, failure detection and the wall limit, on
// test-only components (tests/study/runner_testkit.hpp).
#include <gtest/gtest.h>

#include "study/runner.hpp"
#include "study/scheduler.hpp"
#include "tests/study/runner_testkit.hpp"

#include <string>

using namespace erts;

namespace {

TrialResult run(const study::Cell& cell, std::uint64_t seed, std::int64_t every = 100,
                int episodes = 3) {
  study::Trial t{"t" + std::to_string(seed), &cell, seed};
  study::EvalSpec eval;
  eval.every = every;
  eval.episodes = episodes;
  return study::run_trial(t, eval, testkit::registries());
}

}  // namespace

TEST(RunnerTrial, SameSeedSameDigestDifferentSeedDifferent) {
  auto cell = testkit::make_cell("a", {}, {{"env_steps", "1000"}});
  auto a = run(cell, 3), b = run(cell, 3), c = run(cell, 4);
  ASSERT_EQ(a.status, "done") << a.error;
  EXPECT_EQ(a.digest, b.digest);
  EXPECT_NE(a.digest, c.digest);
  EXPECT_EQ(a.env_steps, 1000);
  EXPECT_EQ(a.digest.size(), 16u);
}

TEST(RunnerTrial, EvaluatesAtEveryMultipleWithTrueReturnMeans) {
  auto cell = testkit::make_cell("a", {}, {{"env_steps", "1000"}});
  auto r = run(cell, 0, 250, 4);
  ASSERT_EQ(r.status, "done") << r.error;
  const Series* ret = r.log.find("eval_return");
  const Series* len = r.log.find("eval_length");
  ASSERT_TRUE(ret && len);
  EXPECT_EQ(ret->x, (std::vector<double>{250, 500, 750, 1000}));
  EXPECT_EQ(len->x, ret->x);
  for (double l : len->y) {
    EXPECT_GT(l, 0);
    EXPECT_LE(l, 50);  // Drift-v0's TimeLimit
  }
  // Evaluation draws only from its own stream: changing eval.episodes leaves training alone.
  auto r2 = run(cell, 0, 250, 7);
  EXPECT_EQ(r.log.find("return")->y, r2.log.find("return")->y);
  EXPECT_EQ(r.log.find("loss")->y, r2.log.find("loss")->y);
  EXPECT_NE(r.log.find("eval_return")->y, r2.log.find("eval_return")->y);
}

TEST(RunnerTrial, NoEvaluationWhenEveryIsZero) {
  auto cell = testkit::make_cell("a", {}, {{"env_steps", "300"}});
  auto r = run(cell, 0, 0);
  EXPECT_EQ(r.status, "done");
  EXPECT_EQ(r.log.find("eval_return"), nullptr);
}

TEST(RunnerTrial, NonFiniteLogValueFailsWithItsPlace) {
  auto cell = testkit::make_cell("nan", {{"nan_at", "120"}}, {{"env_steps", "500"}});
  auto r = run(cell, 0);
  EXPECT_EQ(r.status, "failed");
  EXPECT_EQ(r.error, "non-finite value in curve loss[11]");
  // Deterministic failure: the digest reproduces.
  EXPECT_EQ(r.digest, run(cell, 0).digest);
}

TEST(RunnerTrial, NonFiniteParameterFails) {
  auto cell = testkit::make_cell("p", {{"nan_param", "true"}}, {{"env_steps", "200"}});
  auto r = run(cell, 0);
  EXPECT_EQ(r.status, "failed");
  EXPECT_NE(r.error.find("non-finite final parameter[0]"), std::string::npos) << r.error;
}

TEST(RunnerTrial, ExceptionFailsWithReasonAndKeepsTheLogSoFar) {
  auto cell = testkit::make_cell("t", {{"throw_at", "250"}}, {{"env_steps", "500"}});
  auto r = run(cell, 0);
  EXPECT_EQ(r.status, "failed");
  EXPECT_EQ(r.error, "exception: probe: thrown at step 250");
  EXPECT_EQ(r.env_steps, 249);
  ASSERT_NE(r.log.find("eval_return"), nullptr);
  EXPECT_EQ(r.log.find("eval_return")->x, (std::vector<double>{100, 200}));
}

TEST(RunnerTrial, WallLimitFailsARunawayTrial) {
  auto cell = testkit::make_cell("slow", {{"sleep_ms", "1"}},
                                 {{"env_steps", "100000"}, {"wall_s", "0.2"}});
  auto start = std::chrono::steady_clock::now();
  auto r = run(cell, 0);
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.status, "failed");
  EXPECT_NE(r.error.find("wall-time limit exceeded"), std::string::npos) << r.error;
  EXPECT_LT(s, 2.0);
  EXPECT_GT(r.env_steps, 0);
  EXPECT_LT(r.env_steps, 100000);
}

TEST(RunnerTrial, WallLimitOverrideDisablesIt) {
  auto cell = testkit::make_cell("w", {}, {{"env_steps", "300"}, {"wall_s", "1e-9"}});
  study::Trial t{"t", &cell, 0};
  study::RunTrialOptions o;
  EXPECT_EQ(study::run_trial(t, {}, testkit::registries(), o).status, "failed");
  o.wall_s = 0;
  EXPECT_EQ(study::run_trial(t, {}, testkit::registries(), o).status, "done");
}

TEST(RunnerTrial, MissingBudgetFailsTheTrial) {
  auto cell = testkit::make_cell("nobudget", {}, {});
  auto r = run(cell, 0);
  EXPECT_EQ(r.status, "failed");
  EXPECT_NE(r.error.find("budget.env_steps"), std::string::npos) << r.error;
}

TEST(RunnerTrial, ConfigFromCanonicalReproducesTheTrial) {
  auto cell = testkit::make_cell("c", {{"lr", "0.05"}}, {{"env_steps", "400"}});
  study::Cell rebuilt = cell;
  rebuilt.config = study::config_from_canonical(cell.canonical);
  EXPECT_EQ(rebuilt.config.at("env").type, "Drift-v0");
  EXPECT_EQ(rebuilt.config.at("agent").type, "probe");
  EXPECT_EQ(rebuilt.config.at("agent").params.at("lr").text, "0.05");
  EXPECT_EQ(rebuilt.config.at("budget").type, "");
  EXPECT_EQ(run(cell, 2).digest, run(rebuilt, 2).digest);
}

TEST(RunnerTrial, ParseBudget) {
  auto cell = testkit::make_cell("b", {}, {{"env_steps", "1e4"}, {"iterations", "3"}, {"wall_s", "2.5"}});
  auto b = parse_budget(cell.config);
  EXPECT_EQ(b.env_steps, 10000);
  EXPECT_EQ(b.iterations, 3);
  EXPECT_EQ(b.wall_s, 2.5);
  auto bad = testkit::make_cell("b", {}, {{"env_steps", "lots"}});
  EXPECT_THROW(parse_budget(bad.config), BadInput);
  auto negative = testkit::make_cell("b", {}, {{"iterations", "-1"}});
  EXPECT_THROW(parse_budget(negative.config), BadInput);
  auto unknown = testkit::make_cell("b", {}, {{"env_step", "10"}});
  try {
    parse_budget(unknown.config);
    ADD_FAILURE() << "an unknown budget key was accepted";
  } catch (const BadInput& e) {
    EXPECT_NE(std::string(e.what()).find("env_steps"), std::string::npos) << e.what();  // did you mean
  }
}

// A configuration that did not come through the manifest loader (erts verify re-runs stored ones)
// meets the same composition rule, under every agent, before anything is built: a temperature
// driven by a signal its agent does not measure fails the trial as bad input, naming both.
TEST(RunnerTrial, ATemperatureWhoseSignalTheAgentLacksFailsBeforeTraining) {
  for (const auto& [agent, signal, provided] :
       std::vector<std::tuple<std::string, std::string, std::string>>{
           {"dqn", "reward_std", "agent dqn provides td_error"},
           {"ppo", "reward_std", "agent ppo provides td_error, mean_abs_advantage, per_state"},
           {"grpo", "td_error", "agent grpo provides reward_std, mean_abs_advantage"}}) {
    study::Cell cell;
    cell.label = agent;
    cell.config["env"] = {"CartPole-v1", "m.yaml:2:3", {}};
    cell.config["agent"] = {agent, "m.yaml:3:3", {}};
    cell.config["temperature"] = {"erts", "m.yaml:4:3", {{"signal", {signal, "m.yaml:4:30"}}}};
    cell.config["budget"] = {"", "m.yaml:5:3", {{"env_steps", {"1000", "m.yaml:5:20"}}}};
    cell.id = "cell-" + agent;
    const study::Trial t{"t-" + agent, &cell, 0};
    const TrialResult r = study::run_trial(t, {}, study::default_registries());
    EXPECT_EQ(r.status, "failed") << agent;
    EXPECT_NE(r.error.find("bad input: m.yaml:4:3: temperature erts needs '" + signal +
                           "', which no component of this configuration provides (" + provided),
              std::string::npos)
        << r.error;
    EXPECT_EQ(r.env_steps, 0) << agent;
  }
}
