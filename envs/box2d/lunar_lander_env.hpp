// Env adapter for LunarLander-v3 (Discrete(4)) and LunarLanderContinuous-v3 (Box(-1, 1, (2,)))
// (Gymnasium gymnasium/envs/__init__.py registration; lunar_lander.py lines 262-305 for the
// spaces). The physics is LunarLanderPhysics; this class only maps the Env interface onto it.
#pragma once
#include "envs/box2d/lunar_lander_physics.hpp"
#include "envs/env.hpp"

namespace erts::envs::box2d {

class LunarLanderEnv final : public Env {
 public:
  LunarLanderEnv(const LunarLanderConfig& cfg, int max_episode_steps);
  const LunarLanderPhysics& physics() const { return physics_; }

 protected:
  void do_reset(rng::Generator& np_random, std::span<float> obs) override;
  StepResult do_step_discrete(int a, std::span<float> obs) override;
  StepResult do_step_continuous(std::span<const float> a, std::span<float> obs) override;

 private:
  LunarLanderPhysics physics_;
};

}  // namespace erts::envs::box2d
