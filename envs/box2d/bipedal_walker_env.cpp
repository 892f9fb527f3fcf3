#include "envs/box2d/bipedal_walker_env.hpp"

#include <numbers>
#include <stdexcept>

namespace erts::envs::box2d {

namespace {
// observation_space (lines 201-243): bounds as float32 values.
Space walker_observation_space() {
  const double pi = static_cast<float>(std::numbers::pi);
  Space s;
  s.shape = {BipedalWalkerPhysics::kObsDim};
  s.low = {-pi, -5, -5, -5, -pi, -5, -pi, -5, -0.0, -pi, -5, -pi, -5, -0.0};
  s.high = {pi, 5, 5, 5, pi, 5, pi, 5, 5, pi, 5, pi, 5, 5};
  for (int i = 0; i < 10; ++i) {
    s.low.push_back(-1);
    s.high.push_back(1);
  }
  return s;
}
}  // namespace

BipedalWalkerEnv::BipedalWalkerEnv(bool hardcore, int max_episode_steps) : physics_(hardcore) {
  id_ = hardcore ? "BipedalWalkerHardcore-v3" : "BipedalWalker-v3";
  obs_space_ = walker_observation_space();
  act_space_.shape = {BipedalWalkerPhysics::kActDim};
  act_space_.low.assign(BipedalWalkerPhysics::kActDim, -1.0);
  act_space_.high.assign(BipedalWalkerPhysics::kActDim, 1.0);
  max_episode_steps_ = max_episode_steps;
}

void BipedalWalkerEnv::do_reset(rng::Generator& np_random, std::span<float> obs) {
  physics_.reset(np_random, obs.first<BipedalWalkerPhysics::kObsDim>());
}

StepResult BipedalWalkerEnv::do_step_continuous(std::span<const float> a, std::span<float> obs) {
  if (a.size() != BipedalWalkerPhysics::kActDim)
    throw std::invalid_argument(id_ + ": action must have 4 components");
  // The float32 action is used as Gymnasium uses it (float32 values promoted to float64).
  const std::array<double, 4> action{a[0], a[1], a[2], a[3]};
  const auto out = physics_.step(action, obs.first<BipedalWalkerPhysics::kObsDim>());
  StepResult r;
  r.reward = r.true_reward = out.reward;
  r.terminated = out.terminated;
  return r;
}

}  // namespace erts::envs::box2d
