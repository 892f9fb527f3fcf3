// MountainCar-v0's optional potential-based shaping: r' = r + gamma Phi(s') - Phi(s),
// Phi(s) = scale (0.5 v^2 + 0.0025 sin(3x) / 3), Phi = 0 at termination; true_reward unshaped.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "envs/classic/mountain_car.hpp"
#include "envs/registry.hpp"
#include "gymnasium_data.hpp"

namespace {
using erts::envs::classic::MountainCar;
using erts::envs::classic::MountainCarConfig;

double phi(double scale, double x, double v) {
  return scale * (0.5 * v * v + 0.0025 * std::sin(3 * x) / 3);
}

MountainCarConfig shaped(double scale = 100.0, double gamma = 0.99) {
  MountainCarConfig c;
  c.reward_shaping = true;
  c.shaping_scale = scale;
  c.shaping_gamma = gamma;
  return c;
}

TEST(MountainCarShaping, OffByDefaultInTheRegistry) {
  erts::envs::EnvRegistry r;
  erts::envs::register_classic_envs(r);
  auto plain = r.make("MountainCar-v0");
  auto on = r.make("MountainCar-v0", {{"reward_shaping", {"true", "test"}},
                                      {"shaping_scale", {"50", "test"}}});
  std::vector<float> o1(2), o2(2);
  plain->reset(1, o1);
  on->reset(1, o2);
  auto a = plain->step(2, o1), b = on->step(2, o2);
  EXPECT_EQ(a.reward, -1.0);
  EXPECT_EQ(a.true_reward, -1.0);
  EXPECT_EQ(b.true_reward, -1.0);
  EXPECT_NE(b.reward, -1.0);
  EXPECT_EQ(o1, o2);
}

TEST(MountainCarShaping, ShapedRewardIsPotentialDifferenceAndTrueRewardUnshaped) {
  const double scale = 100.0, gamma = 0.99;
  MountainCar plain, env(shaped(scale, gamma));
  std::vector<float> o1(2), o2(2);
  plain.reset(7, o1);
  env.reset(7, o2);
  erts::rng::Generator arng(17);
  double ret_plain = 0, ret_shaped = 0, ret_true = 0;
  int steps = 0;
  while (!env.needs_reset()) {
    const int a = static_cast<int>(arng.integers(0, 3));
    const double x0 = env.position(), v0 = env.velocity();
    auto rp = plain.step(a, o1);
    auto rs = env.step(a, o2);
    ASSERT_EQ(o1, o2);  // shaping never touches the dynamics
    ASSERT_EQ(rs.terminated, rp.terminated);
    ASSERT_EQ(rs.truncated, rp.truncated);
    EXPECT_EQ(rs.true_reward, rp.reward);
    const double phi1 = rs.terminated ? 0.0 : phi(scale, env.position(), env.velocity());
    EXPECT_NEAR(rs.reward, rp.reward + gamma * phi1 - phi(scale, x0, v0), 1e-12);
    ret_plain += rp.reward, ret_shaped += rs.reward, ret_true += rs.true_reward;
    ++steps;
  }
  EXPECT_EQ(steps, 200);  // random actions never reach the goal: truncated
  EXPECT_EQ(ret_true, ret_plain);
  EXPECT_GT(std::fabs(ret_shaped - ret_plain), 1e-3);
}

// The scripted recording reaches the goal: the terminating step's potential is 0, so its shaped
// reward is r - Phi(s), and (with gamma = 1) the shaped return telescopes to
// return - Phi(s_0).
TEST(MountainCarShaping, PotentialIsZeroAtTermination) {
  int goals = 0;
  for (const auto& rec : erts::testdata::load_jsonl("MountainCar-v0.scripted.jsonl")) {
    const double scale = 100.0;
    MountainCar env(shaped(scale, 1.0));
    std::vector<float> obs(2);
    env.reset(rec["seed"].get<std::uint64_t>(), obs);
    const double phi0 = phi(scale, env.position(), env.velocity());
    double ret = 0, ret_true = 0;
    erts::envs::StepResult r;
    for (const auto& a : rec["actions"]) {
      const double x = env.position(), v = env.velocity();
      r = env.step(a.get<int>(), obs);
      ret += r.reward, ret_true += r.true_reward;
      if (r.terminated) {
        EXPECT_NEAR(r.reward, -1.0 - phi(scale, x, v), 1e-12);
      }
    }
    if (!r.terminated) continue;
    ++goals;
    EXPECT_NEAR(ret, ret_true - phi0, 1e-9);
  }
  EXPECT_GE(goals, 1);
}

}  // namespace
