#include "envs/box2d/lunar_lander_env.hpp"

#include <numbers>
#include <stdexcept>

namespace erts::envs::box2d {

namespace {
StepResult to_result(const LunarLanderPhysics::Outcome& o) {
  StepResult r;
  r.reward = r.true_reward = o.reward;
  r.terminated = o.terminated;
  return r;
}
}  // namespace

LunarLanderEnv::LunarLanderEnv(const LunarLanderConfig& cfg, int max_episode_steps)
    : physics_(cfg) {
  id_ = cfg.continuous ? "LunarLanderContinuous-v3" : "LunarLander-v3";
  const double two_pi = static_cast<float>(2 * std::numbers::pi);
  obs_space_.shape = {LunarLanderPhysics::kObsDim};
  obs_space_.low = {-2.5, -2.5, -10.0, -10.0, -two_pi, -10.0, -0.0, -0.0};
  obs_space_.high = {2.5, 2.5, 10.0, 10.0, two_pi, 10.0, 1.0, 1.0};
  if (cfg.continuous) {
    act_space_.shape = {2};
    act_space_.low = {-1.0, -1.0};
    act_space_.high = {1.0, 1.0};
  } else {
    act_space_.discrete = true;
    act_space_.n = 4;
  }
  max_episode_steps_ = max_episode_steps;
}

void LunarLanderEnv::do_reset(rng::Generator& np_random, std::span<float> obs) {
  physics_.reset(np_random, obs.first<LunarLanderPhysics::kObsDim>());
}

StepResult LunarLanderEnv::do_step_discrete(int a, std::span<float> obs) {
  if (physics_.config().continuous) throw std::logic_error(id_ + " has a continuous action space");
  return to_result(physics_.step_discrete(a, np_random_, obs.first<LunarLanderPhysics::kObsDim>()));
}

StepResult LunarLanderEnv::do_step_continuous(std::span<const float> a, std::span<float> obs) {
  if (!physics_.config().continuous) throw std::logic_error(id_ + " has a discrete action space");
  if (a.size() != 2) throw std::invalid_argument(id_ + ": action must have 2 components");
  // Line 510: np.clip(action, -1, +1).astype(np.float64); the physics clips the float64 copy.
  const std::array<double, 2> action{a[0], a[1]};
  return to_result(
      physics_.step_continuous(action, np_random_, obs.first<LunarLanderPhysics::kObsDim>()));
}

}  // namespace erts::envs::box2d
