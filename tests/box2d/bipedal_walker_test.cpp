// BipedalWalker-v3 / BipedalWalkerHardcore-v3 against Gymnasium's own recordings
// (tests/data/gymnasium/): rollout replay, random-action and heuristic statistics over
// 100 seeds, and EnvPool's checks (same seed same trajectory, bounds).
#include <bit>
#include <cmath>
#include <cstdint>
#include <optional>

#include <box2d/box2d.h>

#include "envs/box2d/bipedal_walker_env.hpp"
#include "gymnasium_data.hpp"

namespace erts::envs::box2d_test {
namespace {

using box2d::BipedalWalkerPhysics;
const char* kIds[] = {"BipedalWalker-v3", "BipedalWalkerHardcore-v3"};

TEST(BipedalWalker, ReplaysGymnasiumRollouts) {
  // Bit for bit: the same source built against Box2D 2.3 (pybox2d's copy) repeats every recorded
  // observation exactly, and so does it on Box2D 2.4 now that erts restores 2.3 where they
  // differ (envs/box2d/box2d23_*): the contact order of 2.4's broad phase (0 steps matched
  // before), 2.4's edge-polygon manifolds and polygon mass rounding (89, 222, 1, 72, 60 /
  // 86, 16, 1, 34, 60 with those three), its TOI sub-step interpolation (89, 300, 300, 72, 60 /
  // 86, 118, 300, 34, 60 with that too), its fat AABBs (every step of every rollout). The
  // polygon-polygon collider, the island integration and the motor setters, restored after,
  // matter in the 100-episode statistics below. Steps matched per seed (0-4) with tolerance 0,
  // that is the whole recording: v3 89, 300, 300, 300, 60; Hardcore 86, 300, 300, 300, 60.
  const int reached[2][5] = {{89, 300, 300, 300, 60}, {86, 300, 300, 300, 60}};
  for (int k = 0; k < 2; ++k) {
    const char* id = kIds[k];
    auto env = make_env(id);
    std::vector<Replay> rs;
    for (const auto& rec : load_jsonl(std::string(id) + ".jsonl")) {
      rs.push_back(replay(*env, rec, 0.0));
      const Replay& r = rs.back();
      ASSERT_LT(r.seed, 5u);
      EXPECT_EQ(r.reset_error, 0.0) << id << " seed " << r.seed;
      EXPECT_GE(r.matched, reached[k][r.seed]) << id << " seed " << r.seed;
    }
    ASSERT_EQ(rs.size(), 5u);
    print_replays(id, rs, 0.0);
  }
}

// Gymnasium bipedal_walker.py BipedalWalkerHeuristics.step_heuristic (lines 783-851), float64.
class WalkerHeuristic {
 public:
  std::array<double, 4> step(const std::vector<float>& sf) {
    std::array<double, 24> s;
    for (int i = 0; i < 24; ++i) s[i] = sf[i];
    const int moving_s_base = 4 + 5 * moving_leg_;
    const int supporting_s_base = 4 + 5 * supporting_leg_;
    std::optional<double> hip_targ[2], knee_targ[2];
    double hip_todo[2] = {0, 0}, knee_todo[2] = {0, 0};
    if (state_ == kStayOnOneLeg) {
      hip_targ[moving_leg_] = 1.1;
      knee_targ[moving_leg_] = -0.6;
      supporting_knee_angle_ += 0.03;
      if (s[2] > kSpeed) supporting_knee_angle_ += 0.03;
      supporting_knee_angle_ = std::min(supporting_knee_angle_, kSupportKneeAngle);
      knee_targ[supporting_leg_] = supporting_knee_angle_;
      if (s[supporting_s_base + 0] < 0.10) state_ = kPutOtherDown;
    }
    if (state_ == kPutOtherDown) {
      hip_targ[moving_leg_] = +0.1;
      knee_targ[moving_leg_] = kSupportKneeAngle;
      knee_targ[supporting_leg_] = supporting_knee_angle_;
      if (s[moving_s_base + 4] != 0.0) {
        state_ = kPushOff;
        supporting_knee_angle_ = std::min(s[moving_s_base + 2], kSupportKneeAngle);
      }
    }
    if (state_ == kPushOff) {
      knee_targ[moving_leg_] = supporting_knee_angle_;
      knee_targ[supporting_leg_] = +1.0;
      if (s[supporting_s_base + 2] > 0.88 || s[2] > 1.2 * kSpeed) {
        state_ = kStayOnOneLeg;
        moving_leg_ = 1 - moving_leg_;
        supporting_leg_ = 1 - moving_leg_;
      }
    }
    // `if hip_targ[0]:` is false for None and for 0.0.
    auto truthy = [](const std::optional<double>& v) { return v && *v != 0.0; };
    if (truthy(hip_targ[0])) hip_todo[0] = 0.9 * (*hip_targ[0] - s[4]) - 0.25 * s[5];
    if (truthy(hip_targ[1])) hip_todo[1] = 0.9 * (*hip_targ[1] - s[9]) - 0.25 * s[10];
    if (truthy(knee_targ[0])) knee_todo[0] = 4.0 * (*knee_targ[0] - s[6]) - 0.25 * s[7];
    if (truthy(knee_targ[1])) knee_todo[1] = 4.0 * (*knee_targ[1] - s[11]) - 0.25 * s[12];
    hip_todo[0] -= 0.9 * (0 - s[0]) - 1.5 * s[1];
    hip_todo[1] -= 0.9 * (0 - s[0]) - 1.5 * s[1];
    knee_todo[0] -= 15.0 * s[3];
    knee_todo[1] -= 15.0 * s[3];
    std::array<double, 4> a{hip_todo[0], knee_todo[0], hip_todo[1], knee_todo[1]};
    for (double& x : a) x = std::clamp(0.5 * x, -1.0, 1.0);
    return a;
  }

 private:
  enum { kStayOnOneLeg = 1, kPutOtherDown = 2, kPushOff = 3 };
  static constexpr double kSpeed = 0.29;
  static constexpr double kSupportKneeAngle = +0.1;
  int state_ = kStayOnOneLeg;
  int moving_leg_ = 0;
  int supporting_leg_ = 1;
  double supporting_knee_angle_ = kSupportKneeAngle;
};

TEST(BipedalWalker, HeuristicReturnsMatchGymnasium) {
  const auto ref = load_json("heuristics.json")["envs"];
  const int limits[] = {1600, 2000};
  for (int k = 0; k < 2; ++k) {
    // As in bipedal_walker.py __main__: reset, first action [0,0,0,0], then the heuristic on the
    // observation each step returns; the float64 actions drive the physics directly.
    BipedalWalkerPhysics phys(k == 1);
    std::vector<double> returns;
    std::vector<int> lengths;
    for (int seed = 0; seed < 100; ++seed) {
      rng::Generator np_random(static_cast<std::uint64_t>(seed));
      std::vector<float> s(24);
      phys.reset(np_random, std::span<float, 24>(s));
      WalkerHeuristic h;
      std::array<double, 4> a{};
      double ret = 0;
      int length = 0;
      for (int t = 0; t < limits[k]; ++t) {
        const auto out = phys.step(a, std::span<float, 24>(s));
        ret += out.reward;
        ++length;
        if (out.terminated) break;
        a = h.step(s);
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
    EXPECT_NEAR(ours.mean, r["mean"].get<double>(), 30.0) << kIds[k];  // EnvPool's acceptance
    // Episode by episode (up to 2000 steps): every one as long as Gymnasium's, with its return.
    const auto same = episode_agreement(returns, lengths, r["returns"], r["lengths"], 1e-9);
    std::printf("%s heuristic: %d of 100 episodes as Gymnasium's (largest return gap %.2g)\n",
                kIds[k], same.same, same.max_gap);
    EXPECT_EQ(same.same, 100) << kIds[k];
  }
}

// The lidar (BipedalWalkerPhysics::lidar_fraction) ray casts only the edges under each ray
// unless an obstacle is near it; its fractions must be world.RayCast's with Gymnasium's
// LidarCallback, bit for bit. The heuristic walks the whole course, over every kind of obstacle.
TEST(BipedalWalker, LidarEqualsWorldRayCast) {
  struct GymLidarCallback final : b2RayCastCallback {
    float fraction = 1.0f;
    float ReportFixture(b2Fixture* f, const b2Vec2&, const b2Vec2&, float x) override {
      if ((f->GetFilterData().categoryBits & 1) == 0) return -1;
      fraction = x;
      return x;
    }
  };
  std::int64_t rays = 0;
  for (int k = 0; k < 2; ++k) {
    BipedalWalkerPhysics phys(k == 1);
    for (int seed = 0; seed < 10; ++seed) {
      rng::Generator np_random(static_cast<std::uint64_t>(seed));
      std::vector<float> s(24);
      phys.reset(np_random, std::span<float, 24>(s));
      WalkerHeuristic h;
      std::array<double, 4> a{};
      for (int t = 0; t < 2000; ++t) {
        const auto out = phys.step(a, std::span<float, 24>(s));
        // The hull: the first dynamic body created (Box2D lists bodies newest first).
        const b2Body* hull = nullptr;
        for (const b2Body* b = phys.world().GetBodyList(); b; b = b->GetNext())
          if (b->GetType() == b2_dynamicBody) hull = b;
        ASSERT_NE(hull, nullptr);
        const b2Vec2 pos = hull->GetPosition();
        for (int i = 0; i < 10; ++i) {
          GymLidarCallback cb;
          const double range = box2d::walker::kLidarRange;
          const b2Vec2 p2(static_cast<float>(pos.x + std::sin(1.5 * i / 10.0) * range),
                          static_cast<float>(pos.y - std::cos(1.5 * i / 10.0) * range));
          phys.world().RayCast(&cb, pos, p2);
          ASSERT_EQ(std::bit_cast<std::uint32_t>(s[14 + i]), std::bit_cast<std::uint32_t>(cb.fraction))
              << kIds[k] << " seed " << seed << " step " << t << " ray " << i;
          ++rays;
        }
        if (out.terminated) break;
        a = h.step(s);
      }
    }
  }
  std::printf("lidar: %lld rays equal world.RayCast's\n", static_cast<long long>(rays));
}

TEST(BipedalWalker, RandomEpisodesMatchGymnasium) {
  const auto ref = load_json("random_episodes.json")["envs"];
  for (const char* id : kIds) {
    auto env = make_env(id);
    const auto& r = ref[id];
    std::vector<double> returns, ref_returns;
    std::vector<int> lengths, ref_lengths;
    int truncated = 0;
    std::vector<float> obs(24);
    const auto& space = env->observation_space();
    for (const auto& ep : r["episodes"]) {
      const auto seed = ep["seed"].get<std::uint64_t>();
      env->reset(seed, obs);
      rng::Generator arng(10000 + seed);
      double ret = 0;
      int length = 0;
      StepResult s;
      do {
        float a[4];
        for (float& x : a) x = static_cast<float>(arng.uniform(-1.0, 1.0));
        if (length < 3) {
          for (int i = 0; i < 4; ++i)
            EXPECT_EQ(double(a[i]), ep["first_actions"][length][i].get<double>());
        }
        s = env->step(std::span<const float>(a, 4), obs);
        ret += s.reward;
        ++length;
        // Lidar fractions and contact flags lie in their bounds by construction; angles and
        // speeds are checked too (Gymnasium does not clip them either).
        for (int i = 0; i < 24; ++i) {
          EXPECT_GE(obs[i], space.low[i]) << id << " seed " << seed << " component " << i;
          EXPECT_LE(obs[i], space.high[i]) << id << " seed " << seed << " component " << i;
        }
      } while (!s.terminated && !s.truncated);
      returns.push_back(ret);
      lengths.push_back(length);
      ref_returns.push_back(ep["return"].get<double>());
      ref_lengths.push_back(ep["length"].get<int>());
      truncated += s.truncated ? 1 : 0;
    }
    const Stats ours = stats(returns);
    const double tol = two_sample_tolerance(ours, r["std"].get<double>(), 100);
    std::printf("%s random: ours %.2f (sd %.2f), Gymnasium %.2f (sd %.2f), tolerance %.2f; "
                "truncated %d vs %d\n",
                id, ours.mean, ours.sd, r["mean"].get<double>(), r["std"].get<double>(), tol,
                truncated, r["n_truncated"].get<int>());
    EXPECT_NEAR(ours.mean, r["mean"].get<double>(), tol) << id;
    const auto same = episode_agreement(returns, lengths, nlohmann::json(ref_returns),
                                        nlohmann::json(ref_lengths), 1e-9);
    std::printf("%s random: %d of 100 episodes as Gymnasium's (largest return gap %.2g)\n", id,
                same.same, same.max_gap);
    EXPECT_EQ(same.same, 100) << id;
  }
}

TEST(BipedalWalker, SameSeedSameTrajectoryDifferentSeedDifferent) {
  for (const char* id : kIds) {
    auto a = make_env(id), b = make_env(id), c = make_env(id);
    std::vector<float> oa(24), ob(24), oc(24);
    a->reset(11, oa);
    b->reset(11, ob);
    c->reset(12, oc);
    EXPECT_EQ(oa, ob);
    EXPECT_NE(oa, oc);
    // reset(seed) depends on the seed alone: an episode in between changes nothing.
    rng::Generator arng(5);
    for (int t = 0; t < 100 && !a->needs_reset(); ++t) {
      float act[4];
      for (float& x : act) x = static_cast<float>(arng.uniform(-1, 1));
      const auto ra = a->step(std::span<const float>(act, 4), oa);
      const auto rb = b->step(std::span<const float>(act, 4), ob);
      ASSERT_EQ(oa, ob) << id << " step " << t;
      ASSERT_EQ(ra.reward, rb.reward);
    }
    a->reset(12, oa);
    EXPECT_EQ(oa, oc);
  }
}

TEST(BipedalWalker, HardcoreTerrainHasObstaclesNormalHasNone) {
  BipedalWalkerPhysics normal(false), hard(true);
  std::vector<float> s(24);
  for (std::uint64_t seed : {0u, 1u, 2u}) {
    rng::Generator g1(seed), g2(seed);
    normal.reset(g1, std::span<float, 24>(s));
    hard.reset(g2, std::span<float, 24>(s));
    EXPECT_TRUE(normal.terrain().polygons.empty());
    EXPECT_FALSE(hard.terrain().polygons.empty());
    EXPECT_EQ(hard.terrain().x.size(), 200u);
  }
}

}  // namespace
}  // namespace erts::envs::box2d_test
