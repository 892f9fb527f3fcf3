// Full-precision actions for the Box2D envs with a Box action space (BipedalWalker-v3,
// BipedalWalkerHardcore-v3, LunarLanderContinuous-v3): driven with full-precision float32
// actions, each reward checked bit for bit against a reference evaluated here from Gymnasium's
// reward expression (3f0476a8c) on the env's own bodies, numpy 1.24's promotions spelled out.
//
// Honesty note: there are no Gymnasium recordings with full-precision actions (the recorded
// rollouts, replayed bit for bit in bipedal_walker_test / lunar_lander_test, use six-decimal
// actions). What this checks is that erts evaluates the reward expression as Gymnasium's Python
// does, given the physics state; the physics itself is covered by those replays.
#include <box2d/box2d.h>

#include <cmath>

#include "envs/box2d/bipedal_walker_env.hpp"
#include "envs/box2d/lunar_lander_env.hpp"
#include "envs/rng/generator.hpp"
#include "gymnasium_data.hpp"

namespace erts::envs::box2d_test {
namespace {

// The heaviest dynamic body: the walker's hull (density 5, legs 1) or the lander (density 5,
// legs 1); no other dynamic body exists without rendering.
const b2Body* heaviest_dynamic_body(const b2World& w) {
  const b2Body* best = nullptr;
  for (const b2Body* b = w.GetBodyList(); b; b = b->GetNext())
    if (b->GetType() == b2_dynamicBody && (!best || b->GetMass() > best->GetMass())) best = b;
  return best;
}

// bipedal_walker.py:587-590. pybox2d hands out the float32 b2Vec2 / angle as Python floats.
double walker_shaping(const b2Body& hull) {
  // 130 * pos[0] / SCALE: Python int * float -> float64, / 30.0 float64 (left to right).
  double shaping = 130 * double(hull.GetPosition().x) / 30.0;
  // shaping -= 5.0 * abs(state[0]): state[0] = hull.angle, a Python float.
  shaping -= 5.0 * std::abs(double(hull.GetAngle()));
  return shaping;
}

TEST(BoxActionReward, BipedalWalkersFullPrecisionActions) {
  for (const char* id : {"BipedalWalker-v3", "BipedalWalkerHardcore-v3"}) {
    int compared = 0, clipped = 0;
    for (std::uint64_t seed : {0u, 1u, 2u}) {
      auto env = make_env(id);
      auto& walker = dynamic_cast<box2d::BipedalWalkerEnv&>(*env);
      std::vector<float> obs(24);
      env->reset(seed, obs);
      const b2Body* hull = heaviest_dynamic_body(walker.physics().world());
      ASSERT_NE(hull, nullptr);
      double prev_shaping = walker_shaping(*hull);  // reset() is step([0, 0, 0, 0])
      rng::Generator g(seed + 3000);
      for (int t = 0; t < 300; ++t) {
        // sample()-like full-precision float32 actions, a quarter of them up to 1.3 in
        // magnitude (np.clip(np.abs(a), 0, 1) then matters).
        const double lim = t % 4 == 0 ? 1.3 : 1.0;
        std::array<float, 4> a;
        for (float& x : a) {
          x = static_cast<float>(g.uniform(-lim, lim));
          clipped += std::fabs(x) > 1.0f;
        }
        const StepResult r = env->step(a, obs);
        const double shaping = walker_shaping(*hull);
        // reward = shaping - self.prev_shaping (prev_shaping is set at reset): float64.
        double ref = shaping - prev_shaping;
        prev_shaping = shaping;
        // for a in action: reward -= 0.00035 * MOTORS_TORQUE * np.clip(np.abs(a), 0, 1)
        //   a is np.float32 (iterating the float32 array); np.abs(a) is np.float32;
        //   np.clip(np.float32, 0, 1) is the clip ufunc on scalars only, so the legacy
        //   promotion is promote_types(float32, int64) = float64 (the value is exact);
        //   0.00035 * MOTORS_TORQUE is evaluated first (Python float * int = float64), then
        //   times the clipped value, float64; reward -= ... float64, in action order.
        for (float x : a) ref -= 0.00035 * 80 * std::clamp(std::abs(double(x)), 0.0, 1.0);
        if (r.terminated && r.reward == -100) break;  // game over / fell off: reward = -100
        ASSERT_EQ(r.reward, ref) << id << " seed " << seed << " t " << t;
        ++compared;
        if (r.terminated || r.truncated) break;
      }
    }
    EXPECT_GT(compared, 100) << id;
    EXPECT_GT(clipped, 0) << id;
  }
}

TEST(BoxActionReward, LunarLanderContinuousFullPrecisionActions) {
  // lunar_lander.py constants: VIEWPORT_W 600, VIEWPORT_H 400, SCALE 30.0, LEG_DOWN 18, FPS 50;
  // helipad_y = H / 4 with H = VIEWPORT_H / SCALE (line 348).
  const double H = 400 / 30.0, helipad_y = H / 4;
  int compared = 0, main_on = 0, side_on = 0;
  for (std::uint64_t seed : {0u, 1u, 2u, 3u, 4u}) {
    auto env = make_env("LunarLanderContinuous-v3");
    auto& lander_env = dynamic_cast<box2d::LunarLanderEnv&>(*env);
    std::vector<float> obs(8);
    env->reset(seed, obs);
    const b2Body* lander = heaviest_dynamic_body(lander_env.physics().world());
    ASSERT_NE(lander, nullptr);
    // Lines 621-644: state in Python floats from pybox2d's float32 values, then shaping.
    auto shaping = [&](const std::vector<float>& o) {
      const b2Vec2 pos = lander->GetPosition(), vel = lander->GetLinearVelocity();
      const double s0 = (double(pos.x) - 600 / 30.0 / 2) / (600 / 30.0 / 2);
      const double s1 = (double(pos.y) - (helipad_y + 18 / 30.0)) / (400 / 30.0 / 2);
      const double s2 = double(vel.x) * (600 / 30.0 / 2) / 50;
      const double s3 = double(vel.y) * (400 / 30.0 / 2) / 50;
      const double s4 = lander->GetAngle();
      const double s6 = o[6], s7 = o[7];  // 1.0 / 0.0 leg contacts, exact in the observation
      // -100 * np.sqrt(s0*s0 + s1*s1): Python float products and sum, np.sqrt on a Python
      // float -> np.float64 (IEEE sqrt, correctly rounded); int * np.float64 -> float64;
      // the five terms summed left to right.
      return -100 * std::sqrt(s0 * s0 + s1 * s1) - 100 * std::sqrt(s2 * s2 + s3 * s3) -
             100 * std::abs(s4) + 10 * s6 + 10 * s7;
    };
    double prev_shaping = shaping(obs);  // reset() is step(np.array([0, 0]))
    rng::Generator g(seed + 4000);
    for (int t = 0; t < 400; ++t) {
      std::array<float, 2> a;
      for (float& x : a) x = static_cast<float>(g.uniform(-1.2, 1.2));  // beyond the box too
      const StepResult r = env->step(a, obs);
      // action = np.clip(action, -1, +1).astype(np.float64): float32 clip (exact), to float64.
      const double a0 = std::clamp(double(a[0]), -1.0, 1.0);
      const double a1 = std::clamp(double(a[1]), -1.0, 1.0);
      // m_power = (np.clip(action[0], 0.0, 1.0) + 1.0) * 0.5 when action[0] > 0.0: float64.
      const double m_power = a0 > 0.0 ? (std::clamp(a0, 0.0, 1.0) + 1.0) * 0.5 : 0.0;
      // s_power = np.clip(np.abs(action[1]), 0.5, 1.0) when np.abs(action[1]) > 0.5: float64.
      const double s_power = std::abs(a1) > 0.5 ? std::clamp(std::abs(a1), 0.5, 1.0) : 0.0;
      main_on += m_power > 0;
      side_on += s_power > 0;
      const double sh = shaping(obs);
      // reward = shaping - prev_shaping; reward -= m_power * 0.30; reward -= s_power * 0.03.
      double ref = sh - prev_shaping;
      prev_shaping = sh;
      ref -= m_power * 0.30;
      ref -= s_power * 0.03;
      if (r.terminated) {  // crash / out of view: -100; at rest: +100 (lines 654-660)
        EXPECT_TRUE(r.reward == -100 || r.reward == 100) << r.reward;
        break;
      }
      ASSERT_EQ(r.reward, ref) << "seed " << seed << " t " << t;
      ++compared;
    }
  }
  EXPECT_GT(compared, 200);
  EXPECT_GT(main_on, 0);
  EXPECT_GT(side_on, 0);
}

}  // namespace
}  // namespace erts::envs::box2d_test
