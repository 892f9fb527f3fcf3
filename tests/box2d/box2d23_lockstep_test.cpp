// Walkers stepped together (BipedalWalkerPhysics::step_together: their worlds in lockstep,
// the revolute rows in vector lanes, box2d23_lockstep.hpp) give every walker the bits it has
// stepped alone: observations, rewards and terminations, over whole episodes with resets, for
// normal and hardcore walkers in one group, with the lanes and without them.
#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <memory>
#include <span>
#include <vector>

#include "envs/box2d/bipedal_walker_physics.hpp"
#include "envs/registry.hpp"
#include "envs/box2d/box2d23_lockstep.hpp"
#include "envs/box2d/box2d23_revolute_lanes.hpp"
#include "envs/rng/generator.hpp"

namespace erts::envs::box2d_test {
namespace {

using box2d::BipedalWalkerPhysics;
using Obs = std::array<float, BipedalWalkerPhysics::kObsDim>;
using Act = std::array<double, BipedalWalkerPhysics::kActDim>;

// n walkers stepped alone and n stepped together, from the same resets and actions, for
// `steps` steps; every step's results compared bit for bit. Returns the steps compared.
int compare(int n, int steps, box2d::Lanes23 lanes) {
  std::vector<std::unique_ptr<BipedalWalkerPhysics>> alone, together;
  std::vector<Obs> oa(static_cast<std::size_t>(n)), ot(static_cast<std::size_t>(n));
  std::uint64_t next_seed = 100;
  auto reset = [&](int k) {
    const std::uint64_t seed = next_seed++;
    rng::Generator ga(seed), gt(seed);
    alone[static_cast<std::size_t>(k)]->reset(ga, std::span<float, 24>(oa[static_cast<std::size_t>(k)]));
    together[static_cast<std::size_t>(k)]->reset(gt, std::span<float, 24>(ot[static_cast<std::size_t>(k)]));
  };
  for (int k = 0; k < n; ++k) {
    alone.push_back(std::make_unique<BipedalWalkerPhysics>(k % 3 == 2));
    together.push_back(std::make_unique<BipedalWalkerPhysics>(k % 3 == 2));
    reset(k);
  }
  rng::Generator actions(7);
  std::vector<Act> act(static_cast<std::size_t>(n));
  std::vector<BipedalWalkerPhysics*> group;
  for (auto& w : together) group.push_back(w.get());
  std::vector<std::span<const double, 4>> acts;
  std::vector<std::span<float, 24>> obs;
  for (int k = 0; k < n; ++k) {
    acts.emplace_back(act[static_cast<std::size_t>(k)]);
    obs.emplace_back(ot[static_cast<std::size_t>(k)]);
  }
  std::vector<BipedalWalkerPhysics::Outcome> out(static_cast<std::size_t>(n));
  int compared = 0;
  for (int t = 0; t < steps; ++t) {
    for (auto& a : act)
      for (double& x : a) x = actions.uniform(-1.0, 1.0);
    BipedalWalkerPhysics::step_together(group, acts, obs, out, lanes);
    for (int k = 0; k < n; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      const auto r = alone[uk]->step(act[uk], std::span<float, 24>(oa[uk]));
      EXPECT_EQ(std::memcmp(oa[uk].data(), ot[uk].data(), sizeof(Obs)), 0) << "walker " << k << " step " << t;
      EXPECT_EQ(std::memcmp(&r.reward, &out[uk].reward, sizeof(double)), 0) << "walker " << k << " step " << t;
      EXPECT_EQ(r.terminated, out[uk].terminated) << "walker " << k << " step " << t;
      if (::testing::Test::HasFailure()) return compared;
      ++compared;
      if (r.terminated) reset(k);
    }
  }
  return compared;
}

TEST(Box2D23Lockstep, EightWalkersTogetherAreEachWalkerAloneInLanes) {
  const auto laned0 = box2d::box2d23_laned_steps();
  EXPECT_EQ(compare(8, 400, box2d::Lanes23::automatic), 8 * 400);
  if (box2d::revolute_lanes23_supported()) {
    EXPECT_GT(box2d::box2d23_laned_steps(), laned0) << "the rows never ran in lanes";
  }
}

TEST(Box2D23Lockstep, TogetherWithoutLanesAndInGroupsThatDoNotFillTheLanes) {
  EXPECT_EQ(compare(3, 300, box2d::Lanes23::off), 3 * 300);
  EXPECT_EQ(compare(11, 150, box2d::Lanes23::automatic), 11 * 150);  // a group of 8, one of 3
  EXPECT_EQ(compare(1, 200, box2d::Lanes23::automatic), 200);
}

// Env::step_all of walker envs is their steps one by one, the TimeLimit included: the same
// observations, rewards, terminations and truncations, and the same elapsed counts.
TEST(Box2D23Lockstep, StepAllOfWalkerEnvsIsEachEnvsStep) {
  EnvRegistry reg;
  register_box2d_envs(reg);
  const RawParams short_limit{{"max_episode_steps", {"60", "test"}}};
  constexpr int n = 6;
  std::vector<std::unique_ptr<Env>> alone, together;
  for (int k = 0; k < n; ++k) {
    const char* id = k % 2 ? "BipedalWalkerHardcore-v3" : "BipedalWalker-v3";
    alone.push_back(reg.make(id, short_limit));
    together.push_back(reg.make(id, short_limit));
  }
  std::vector<std::vector<float>> oa(n, std::vector<float>(24)), ot = oa, act(n, std::vector<float>(4));
  std::vector<Env*> group;
  std::vector<std::span<const float>> acts;
  std::vector<std::span<float>> obs;
  for (int k = 0; k < n; ++k) {
    group.push_back(together[static_cast<std::size_t>(k)].get());
    acts.emplace_back(act[static_cast<std::size_t>(k)]);
    obs.emplace_back(ot[static_cast<std::size_t>(k)]);
  }
  std::vector<StepResult> results(n);
  rng::Generator actions(3);
  std::uint64_t seed = 40;
  int truncations = 0;
  for (int t = 0; t < 250; ++t) {
    for (int k = 0; k < n; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      if (alone[uk]->needs_reset()) {
        ASSERT_TRUE(together[uk]->needs_reset());
        alone[uk]->reset(seed, oa[uk]);
        together[uk]->reset(seed++, ot[uk]);
      }
      for (float& x : act[uk]) x = static_cast<float>(actions.uniform(-1.0, 1.0));
    }
    Env::step_all(group, acts, obs, results);
    for (int k = 0; k < n; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      const StepResult r = alone[uk]->step(act[uk], oa[uk]);
      ASSERT_EQ(std::memcmp(oa[uk].data(), ot[uk].data(), 24 * sizeof(float)), 0) << k << " " << t;
      ASSERT_EQ(std::memcmp(&r.reward, &results[uk].reward, sizeof(double)), 0) << k << " " << t;
      ASSERT_EQ(r.terminated, results[uk].terminated) << k << " " << t;
      ASSERT_EQ(r.truncated, results[uk].truncated) << k << " " << t;
      ASSERT_EQ(alone[uk]->elapsed_steps(), together[uk]->elapsed_steps());
      truncations += r.truncated ? 1 : 0;
    }
  }
  EXPECT_GT(truncations, 0) << "no episode reached the time limit";
}

}  // namespace
}  // namespace erts::envs::box2d_test
