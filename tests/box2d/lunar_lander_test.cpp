// LunarLander-v3 / LunarLanderContinuous-v3 against Gymnasium's own recordings
// (tests/data/gymnasium/): rollout replay, random-action and heuristic statistics over
// 100 seeds, and EnvPool's checks (same seed same trajectory, bounds).
#include <cmath>

#include "envs/box2d/lunar_lander_env.hpp"
#include "gymnasium_data.hpp"

namespace erts::envs::box2d_test {
namespace {

using box2d::LunarLanderConfig;
using box2d::LunarLanderPhysics;

const char* kIds[] = {"LunarLander-v3", "LunarLanderContinuous-v3"};

TEST(LunarLander, ReplaysGymnasiumRollouts) {
  // Bit for bit, every recorded step: Box2D 2.3's behaviour restored on 2.4 (envs/box2d/
  // box2d23_*; the lander uses 2.3's polygon mass and contact order too). Before the solver,
  // broad-phase and collision ports, steps matched within 1e-4: discrete 58, 98, 85, 93, 97,
  // continuous 64, 111, 49, 95, 165.
  for (int k = 0; k < 2; ++k) {
    auto env = make_env(kIds[k]);
    std::vector<Replay> rs;
    for (const auto& rec : load_jsonl(std::string(kIds[k]) + ".jsonl")) {
      rs.push_back(replay(*env, rec, 0.0));
      EXPECT_EQ(rs.back().reset_error, 0.0) << kIds[k] << " seed " << rs.back().seed;
      EXPECT_EQ(rs.back().matched, rs.back().recorded_steps) << kIds[k] << " seed " << rs.back().seed;
    }
    ASSERT_EQ(rs.size(), 5u);
    print_replays(kIds[k], rs, 0.0);
  }
}

// Gymnasium lunar_lander.py heuristic() (lines 791-841), in float64 from the float32 obs.
std::vector<double> heuristic(const std::vector<float>& s, bool continuous) {
  double angle_targ = double(s[0]) * 0.5 + double(s[2]) * 1.0;
  if (angle_targ > 0.4) angle_targ = 0.4;
  if (angle_targ < -0.4) angle_targ = -0.4;
  const double hover_targ = 0.55 * std::abs(double(s[0]));
  double angle_todo = (angle_targ - s[4]) * 0.5 - (s[5]) * 1.0;
  double hover_todo = (hover_targ - s[1]) * 0.5 - (s[3]) * 0.5;
  if (s[6] != 0.0f || s[7] != 0.0f) {
    angle_todo = 0;
    hover_todo = -(double(s[3])) * 0.5;
  }
  if (continuous)
    return {std::clamp(hover_todo * 20 - 1, -1.0, 1.0), std::clamp(-angle_todo * 20, -1.0, 1.0)};
  int a = 0;
  if (hover_todo > std::abs(angle_todo) && hover_todo > 0.05)
    a = 2;
  else if (angle_todo < -0.05)
    a = 3;
  else if (angle_todo > +0.05)
    a = 1;
  return {double(a)};
}

TEST(LunarLander, HeuristicReturnsMatchGymnasium) {
  const auto ref = load_json("heuristics.json")["envs"];
  for (int k = 0; k < 2; ++k) {
    const bool continuous = k == 1;
    // The heuristic hands Gymnasium a float64 array: drive the physics directly with it.
    LunarLanderConfig cfg;
    cfg.continuous = continuous;
    LunarLanderPhysics phys(cfg);
    std::vector<double> returns;
    std::vector<int> lengths;
    for (int seed = 0; seed < 100; ++seed) {
      rng::Generator np_random(static_cast<std::uint64_t>(seed));
      std::vector<float> s(8);
      phys.reset(np_random, std::span<float, 8>(s));
      double ret = 0;
      int length = 0;
      for (int t = 0; t < 1000; ++t) {
        const auto a = heuristic(s, continuous);
        const auto out =
            continuous ? phys.step_continuous(std::span<const double, 2>(a.data(), 2), np_random,
                                              std::span<float, 8>(s))
                       : phys.step_discrete(static_cast<int>(a[0]), np_random, std::span<float, 8>(s));
        ret += out.reward;
        ++length;
        if (out.terminated) break;
      }
      returns.push_back(ret);
      lengths.push_back(length);
    }
    const Stats ours = stats(returns);
    const auto& r = ref[kIds[k]];
    const double tol = two_sample_tolerance(ours, r["std_ddof1"].get<double>(), 100);
    std::printf("%s heuristic: ours %.2f (sd %.2f), Gymnasium %.2f (sd %.2f), tolerance %.2f\n",
                kIds[k], ours.mean, ours.sd, r["mean"].get<double>(), r["std_ddof1"].get<double>(),
                tol);
    EXPECT_NEAR(ours.mean, r["mean"].get<double>(), tol) << kIds[k];
    // EnvPool's own acceptance (+-20 discrete, +-10 continuous).
    EXPECT_NEAR(ours.mean, r["mean"].get<double>(), continuous ? 10.0 : 20.0) << kIds[k];
    // Episode by episode: every one as long as Gymnasium's, with its return.
    const auto same = episode_agreement(returns, lengths, r["returns"], r["lengths"], 1e-9);
    std::printf("%s heuristic: %d of 100 episodes as Gymnasium's (largest return gap %.2g)\n",
                kIds[k], same.same, same.max_gap);
    EXPECT_EQ(same.same, 100) << kIds[k];
  }
}

TEST(LunarLander, RandomEpisodesMatchGymnasium) {
  const auto ref = load_json("random_episodes.json")["envs"];
  for (int k = 0; k < 2; ++k) {
    auto env = make_env(kIds[k]);
    const auto& r = ref[kIds[k]];
    std::vector<double> returns, ref_returns;
    std::vector<int> lengths, ref_lengths;
    int first_actions_checked = 0;
    std::vector<float> obs(8);
    for (const auto& ep : r["episodes"]) {
      const auto seed = ep["seed"].get<std::uint64_t>();
      env->reset(seed, obs);
      rng::Generator arng(10000 + seed);
      double ret = 0;
      int length = 0;
      StepResult s;
      do {
        if (env->action_space().discrete) {
          const int a = static_cast<int>(arng.integers(0, 4));
          if (length < 3) {
            EXPECT_EQ(a, ep["first_actions"][length].get<int>());
          }
          s = env->step(a, obs);
        } else {
          const float a[2] = {static_cast<float>(arng.uniform(-1.0, 1.0)),
                              static_cast<float>(arng.uniform(-1.0, 1.0))};
          if (length < 3) {
            for (int i = 0; i < 2; ++i)
              EXPECT_EQ(double(a[i]), ep["first_actions"][length][i].get<double>());
          }
          s = env->step(std::span<const float>(a, 2), obs);
        }
        if (length < 3) ++first_actions_checked;
        ret += s.reward;
        ++length;
        for (int i = 0; i < 8; ++i) {
          EXPECT_GE(obs[i], env->observation_space().low[i]) << kIds[k] << " seed " << seed;
          EXPECT_LE(obs[i], env->observation_space().high[i]) << kIds[k] << " seed " << seed;
        }
      } while (!s.terminated && !s.truncated);
      returns.push_back(ret);
      lengths.push_back(length);
      ref_returns.push_back(ep["return"].get<double>());
      ref_lengths.push_back(ep["length"].get<int>());
    }
    EXPECT_EQ(first_actions_checked, 300);
    const Stats ours = stats(returns);
    const double tol = two_sample_tolerance(ours, r["std"].get<double>(), 100);
    std::printf("%s random: ours %.2f (sd %.2f), Gymnasium %.2f (sd %.2f), tolerance %.2f\n",
                kIds[k], ours.mean, ours.sd, r["mean"].get<double>(), r["std"].get<double>(), tol);
    EXPECT_NEAR(ours.mean, r["mean"].get<double>(), tol) << kIds[k];
    const auto same = episode_agreement(returns, lengths, nlohmann::json(ref_returns),
                                        nlohmann::json(ref_lengths), 1e-9);
    std::printf("%s random: %d of 100 episodes as Gymnasium's (largest return gap %.2g)\n",
                kIds[k], same.same, same.max_gap);
    EXPECT_EQ(same.same, 100) << kIds[k];
  }
}

TEST(LunarLander, SameSeedSameTrajectoryDifferentSeedDifferent) {
  for (const char* id : kIds) {
    auto a = make_env(id), b = make_env(id);
    std::vector<float> oa(8), ob(8), oc(8);
    a->reset(7, oa);
    b->reset(7, ob);
    EXPECT_EQ(oa, ob);
    auto c = make_env(id);
    c->reset(8, oc);
    EXPECT_NE(oa, oc);
    rng::Generator arng(1);
    for (int t = 0; t < 50 && !a->needs_reset(); ++t) {
      StepResult ra, rb;
      if (a->action_space().discrete) {
        const int act = static_cast<int>(arng.integers(0, 4));
        ra = a->step(act, oa);
        rb = b->step(act, ob);
      } else {
        const float act[2] = {float(arng.uniform(-1, 1)), float(arng.uniform(-1, 1))};
        ra = a->step(std::span<const float>(act, 2), oa);
        rb = b->step(std::span<const float>(act, 2), ob);
      }
      ASSERT_EQ(oa, ob) << id << " step " << t;
      ASSERT_EQ(ra.reward, rb.reward);
    }
  }
}

TEST(LunarLander, WindDrawsIndicesAndChangesTheFlight) {
  EnvRegistry r;
  register_box2d_envs(r);
  auto calm = r.make("LunarLander-v3");
  auto windy = r.make("LunarLander-v3", {{"enable_wind", {"true", "test"}}});
  std::vector<float> oc(8), ow(8);
  calm->reset(3, oc);
  windy->reset(3, ow);
  // Same terrain and push, but the wind is applied in the reset step and the two wind indices
  // are drawn before the reset step's dispersion: the observations differ.
  EXPECT_NE(oc, ow);
  EXPECT_THROW(r.make("LunarLander-v3", {{"gravity", {"-12.5", "test"}}}), std::exception);
}

}  // namespace
}  // namespace erts::envs::box2d_test
