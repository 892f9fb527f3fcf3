// MountainCarContinuous-v0, following gymnasium/envs/classic_control/continuous_mountain_car.py
// at Gymnasium 3f0476a8c (Continuous_MountainCarEnv, lines 116-194). Its float32 details, as
// numpy 1.24 evaluates them: the state is float64 after reset but stored as float32 after every
// step (line 178), while each step's arithmetic runs in float64 (np.float32 scalar * Python
// float promotes to float64 before NEP 50); the reward uses the unclipped action (line 176).
#pragma once
#include "core/params.hpp"
#include "envs/env.hpp"

namespace erts::envs::classic {

struct ContinuousMountainCarConfig {
  int max_episode_steps = 999;  // registered default of MountainCarContinuous-v0
  static Schema schema();
  static ContinuousMountainCarConfig from(const ParamSet& p);
};

class ContinuousMountainCar final : public Env {
 public:
  explicit ContinuousMountainCar(const ContinuousMountainCarConfig& cfg = {});

 protected:
  void do_reset(rng::Generator& np_random, std::span<float> obs) override;
  StepResult do_step_continuous(std::span<const float> a, std::span<float> obs) override;

 private:
  double pos_ = 0.0, vel_ = 0.0;
};

}  // namespace erts::envs::classic
