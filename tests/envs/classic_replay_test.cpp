// The classic-control envs against Gymnasium's own recordings: every rollout of
// <EnvId>.jsonl and <EnvId>.scripted.jsonl (obs and rewards to 1e-6, flags exactly), the
// random-action episodes of random_episodes.json (actions regenerated with our numpy
// Generator), and spaces.json.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "envs/registry.hpp"
#include "envs/rng/generator.hpp"
#include "gymnasium_data.hpp"

namespace {
using erts::envs::Env;
using erts::envs::EnvRegistry;
using nlohmann::json;
namespace td = erts::testdata;

const std::vector<std::string> kEnvs = {"CartPole-v1", "MountainCar-v0", "MountainCarContinuous-v0", "Acrobot-v1",
                       "Pendulum-v1"};

const EnvRegistry& registry() {
  static const EnvRegistry r = [] {
    EnvRegistry x;
    erts::envs::register_classic_envs(x);
    return x;
  }();
  return r;
}

struct ReplayStats {
  int rollouts = 0, steps = 0;
  double max_obs_err = 0, max_rew_err = 0;
};

// Replays one recorded rollout; returns false (with gtest failures) on the first mismatch.
void replay(const json& rec, ReplayStats& st) {
  const std::string id = rec["env"].get<std::string>();
  auto env = registry().make(id);
  const int n_obs = env->observation_space().flat_size();
  std::vector<float> obs(n_obs);
  env->reset(rec["seed"].get<std::uint64_t>(), obs);
  const auto& r0 = rec["reset_obs"];
  ASSERT_EQ(static_cast<int>(r0.size()), n_obs);
  for (int i = 0; i < n_obs; ++i) {
    double e = std::fabs(obs[i] - r0[i].get<double>());
    st.max_obs_err = std::max(st.max_obs_err, e);
    ASSERT_LE(e, 1e-6) << "reset obs[" << i << "]";
  }
  const auto& actions = rec["actions"];
  ASSERT_EQ(actions.size(), rec["obs"].size());
  for (std::size_t t = 0; t < actions.size(); ++t) {
    SCOPED_TRACE("step " + std::to_string(t));
    ASSERT_FALSE(env->needs_reset());
    erts::envs::StepResult r;
    if (env->action_space().discrete) {
      r = env->step(actions[t].get<int>(), obs);
    } else {
      std::vector<float> a;
      for (const auto& v : actions[t]) a.push_back(static_cast<float>(v.get<double>()));
      r = env->step(a, obs);
    }
    const auto& eo = rec["obs"][t];
    for (int i = 0; i < n_obs; ++i) {
      double e = std::fabs(obs[i] - eo[i].get<double>());
      st.max_obs_err = std::max(st.max_obs_err, e);
      ASSERT_LE(e, 1e-6) << "obs[" << i << "] " << obs[i] << " vs " << eo[i];
    }
    double er = std::fabs(r.reward - rec["rewards"][t].get<double>());
    st.max_rew_err = std::max(st.max_rew_err, er);
    ASSERT_LE(er, 1e-6) << "reward " << r.reward << " vs " << rec["rewards"][t];
    EXPECT_EQ(r.true_reward, r.reward);  // no shaping by default
    ASSERT_EQ(r.terminated, rec["terminated"][t].get<bool>());
    ASSERT_EQ(r.truncated, rec["truncated"][t].get<bool>());
    ++st.steps;
  }
  ++st.rollouts;
}

class GymnasiumReplay : public ::testing::TestWithParam<std::string> {};

TEST_P(GymnasiumReplay, RandomActionRollouts) {
  ReplayStats st;
  for (const auto& rec : td::load_jsonl(GetParam() + ".jsonl")) {
    SCOPED_TRACE("seed " + rec["seed"].dump());
    replay(rec, st);
    if (HasFatalFailure()) return;
  }
  EXPECT_EQ(st.rollouts, 5);
  RecordProperty("max_obs_err", std::to_string(st.max_obs_err));
  std::printf("%s: %d rollouts, %d steps, max |obs err| %.3g, max |reward err| %.3g\n",
              GetParam().c_str(), st.rollouts, st.steps, st.max_obs_err, st.max_rew_err);
}

TEST_P(GymnasiumReplay, ScriptedRollouts) {
  if (GetParam() == "Pendulum-v1") GTEST_SKIP() << "no scripted recording for Pendulum-v1";
  ReplayStats st;
  bool any_terminated = false, any_truncated = false;
  for (const auto& rec : td::load_jsonl(GetParam() + ".scripted.jsonl")) {
    SCOPED_TRACE("scripted seed " + rec["seed"].dump());
    replay(rec, st);
    if (HasFatalFailure()) return;
    for (const auto& b : rec["terminated"]) any_terminated |= b.get<bool>();
    for (const auto& b : rec["truncated"]) any_truncated |= b.get<bool>();
  }
  EXPECT_EQ(st.rollouts, 3);
  // The scripted controllers reach the branches random actions do not.
  if (GetParam() == "CartPole-v1") EXPECT_TRUE(any_truncated);
  else EXPECT_TRUE(any_terminated);
  std::printf("%s scripted: %d rollouts, %d steps, max |obs err| %.3g, max |reward err| %.3g\n",
              GetParam().c_str(), st.rollouts, st.steps, st.max_obs_err, st.max_rew_err);
}

TEST_P(GymnasiumReplay, RandomEpisodesReturnsAndLengths) {
  const json all = td::load_json("random_episodes.json");
  const json& e = all["envs"][GetParam()];
  auto env = registry().make(GetParam());
  ASSERT_EQ(env->max_episode_steps(), e["max_episode_steps"].get<int>());
  const auto& as = env->action_space();
  std::vector<float> obs(env->observation_space().flat_size()), a(as.flat_size());
  int n = 0;
  double sum = 0;
  for (const auto& ep : e["episodes"]) {
    const auto seed = ep["seed"].get<std::uint64_t>();
    SCOPED_TRACE("seed " + std::to_string(seed));
    env->reset(seed, obs);
    erts::rng::Generator arng(10000 + seed);  // protocol: default_rng(10_000 + s) after reset
    double ret = 0;
    int len = 0;
    erts::envs::StepResult r;
    const auto& first = ep["first_actions"];
    while (!env->needs_reset()) {
      if (as.discrete) {
        const int act = static_cast<int>(arng.integers(0, as.n));
        if (len < static_cast<int>(first.size())) {
          ASSERT_EQ(act, first[len].get<int>());
        }
        r = env->step(act, obs);
      } else {
        for (int i = 0; i < as.flat_size(); ++i)
          a[i] = static_cast<float>(arng.uniform(as.low[i], as.high[i]));
        if (len < static_cast<int>(first.size())) {
          for (int i = 0; i < as.flat_size(); ++i)
            ASSERT_EQ(a[i], static_cast<float>(first[len][i].get<double>()));
        }
        r = env->step(a, obs);
      }
      ret += r.reward;
      ++len;
    }
    EXPECT_EQ(len, ep["length"].get<int>());
    EXPECT_NEAR(ret, ep["return"].get<double>(), 1e-6);
    EXPECT_EQ(r.terminated, ep["terminated"].get<bool>());
    EXPECT_EQ(r.truncated, ep["truncated"].get<bool>());
    sum += ret;
    ++n;
  }
  EXPECT_EQ(n, e["n_episodes"].get<int>());
  EXPECT_NEAR(sum / n, e["mean"].get<double>(), 1e-6);
}

TEST_P(GymnasiumReplay, SpacesMatchGymnasium) {
  const json sp = td::load_json("spaces.json")["envs"][GetParam()];
  auto env = registry().make(GetParam());
  EXPECT_EQ(env->max_episode_steps(), sp["max_episode_steps"].get<int>());
  auto check_box = [](const erts::envs::Space& s, const json& j) {
    ASSERT_FALSE(s.discrete);
    EXPECT_EQ(s.shape, j["shape"].get<std::vector<int>>());
    ASSERT_EQ(s.low.size(), j["low"].size());
    for (std::size_t i = 0; i < s.low.size(); ++i) {
      EXPECT_EQ(s.low[i], td::bound_value(j["low"][i])) << i;
      EXPECT_EQ(s.high[i], td::bound_value(j["high"][i])) << i;
    }
  };
  check_box(env->observation_space(), sp["observation_space"]);
  if (sp["action_space"]["type"] == "Discrete") {
    EXPECT_TRUE(env->action_space().discrete);
    EXPECT_EQ(env->action_space().n, sp["action_space"]["n"].get<int>());
  } else {
    check_box(env->action_space(), sp["action_space"]);
  }
}

// EnvPool's checks: same seed, same output; another seed, another; observations in bounds.
TEST_P(GymnasiumReplay, SeedingAndBounds) {
  auto e1 = registry().make(GetParam()), e2 = registry().make(GetParam());
  const int n = e1->observation_space().flat_size();
  std::vector<float> o1(n), o2(n), o3(n);
  e1->reset(3, o1);
  e2->reset(3, o2);
  EXPECT_EQ(o1, o2);
  e2->reset(4, o3);
  EXPECT_NE(o1, o3);
  // An unseeded reset continues the generator: differs from the seeded one.
  e1->reset(std::nullopt, o2);
  EXPECT_NE(o1, o2);
  erts::rng::Generator arng(1);
  const auto& os = e1->observation_space();
  const auto& as = e1->action_space();
  std::vector<float> a(as.flat_size());
  for (int t = 0; t < 2000; ++t) {
    if (e1->needs_reset()) e1->reset(std::nullopt, o1);
    if (as.discrete)
      e1->step(static_cast<int>(arng.integers(0, as.n)), o1);
    else {
      for (int i = 0; i < as.flat_size(); ++i)
        a[i] = static_cast<float>(arng.uniform(2 * as.low[i], 2 * as.high[i]));  // clipped
      e1->step(a, o1);
    }
    for (int i = 0; i < n; ++i) {
      ASSERT_GE(o1[i], os.low[i]) << t << " " << i;
      ASSERT_LE(o1[i], os.high[i]) << t << " " << i;
    }
  }
}

TEST_P(GymnasiumReplay, TruncatesAtMaxEpisodeStepsParameter) {
  auto env = registry().make(GetParam(), {{"max_episode_steps", {"7", "test"}}});
  EXPECT_EQ(env->max_episode_steps(), 7);
  std::vector<float> obs(env->observation_space().flat_size());
  std::vector<float> a(env->action_space().flat_size(), 0.0f);
  env->reset(0, obs);
  int t = 0;
  erts::envs::StepResult r;
  while (!env->needs_reset()) {
    r = env->action_space().discrete ? env->step(1, obs) : env->step(a, obs);
    ++t;
  }
  if (!r.terminated) {
    EXPECT_EQ(t, 7);
    EXPECT_TRUE(r.truncated);
  }
  EXPECT_LE(t, 7);
}

INSTANTIATE_TEST_SUITE_P(Classic, GymnasiumReplay, ::testing::ValuesIn(kEnvs),
                         [](const auto& info) {
                           std::string s = info.param;
                           for (char& c : s)
                             if (c == '-') c = '_';
                           return s;
                         });

TEST(ClassicRegistry, UnknownKeyIsBadInput) {
  EXPECT_THROW(registry().make("CartPole-v1", {{"max_episod_steps", {"7", "--set"}}}),
               std::exception);
  EXPECT_THROW(registry().make("MountainCarContinuous-v0", {{"reward_shaping", {"true", "x"}}}),
               std::exception);
  EXPECT_THROW(registry().make("Acrobot-v1", {{"integrator", {"euler", "x"}}}), std::exception);
}

}  // namespace
