// Env adapter for BipedalWalker-v3 and BipedalWalkerHardcore-v3 (Gymnasium
// gymnasium/envs/__init__.py registration; bipedal_walker.py lines 176-243 for the spaces).
// The physics is BipedalWalkerPhysics; this class only maps the Env interface onto it.
#pragma once
#include "envs/box2d/bipedal_walker_physics.hpp"
#include "envs/env.hpp"

namespace erts::envs::box2d {

class BipedalWalkerEnv final : public Env {
 public:
  BipedalWalkerEnv(bool hardcore, int max_episode_steps);
  const BipedalWalkerPhysics& physics() const { return physics_; }

 protected:
  void do_reset(rng::Generator& np_random, std::span<float> obs) override;
  StepResult do_step_continuous(std::span<const float> a, std::span<float> obs) override;
  // The walkers' physics of every env in `envs` in lockstep (BipedalWalkerPhysics::step_together).
  bool do_step_continuous_together(std::span<Env* const> envs,
                                   std::span<const std::span<const float>> actions,
                                   std::span<const std::span<float>> obs,
                                   std::span<StepResult> out) override;

 private:
  BipedalWalkerPhysics physics_;
};

}  // namespace erts::envs::box2d
