// Env adapter for CarRacing-v3 (Gymnasium gymnasium/envs/__init__.py registration, car_racing.py
// CarRacing.__init__ for the spaces). The physics is CarRacingPhysics; this class only maps the
// Env interface onto it.
//
// The observation (96x96x3 uint8 "state_pixels", flattened HWC into the float buffer, values
// 0-255) is car_racing_render's port of Gymnasium's pygame drawing: equal to Gymnasium's
// recorded frames, every pixel, the reward counter's digits too (tests/box2d/car_racing_test.cpp).
// Rewards, termination and the car's motion do not depend on it.
#pragma once
#include "envs/box2d/car_racing_physics.hpp"
#include "envs/env.hpp"

namespace erts::envs::box2d {

class CarRacingEnv final : public Env {
 public:
  CarRacingEnv(const CarRacingConfig& cfg, int max_episode_steps);
  const CarRacingPhysics& physics() const { return physics_; }

 protected:
  void do_reset(rng::Generator& np_random, std::span<float> obs) override;
  StepResult do_step_discrete(int a, std::span<float> obs) override;
  StepResult do_step_continuous(std::span<const float> a, std::span<float> obs) override;

 private:
  void observe(std::span<float> obs) const;
  CarRacingPhysics physics_;
};

}  // namespace erts::envs::box2d
