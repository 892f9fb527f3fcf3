// MountainCar-v0, following gymnasium/envs/classic_control/mountain_car.py at Gymnasium
// 3f0476a8c (MountainCarEnv, lines 108-170): a discrete update rule in float64, not an ODE, so
// no integrator. Extension (not in Gymnasium, off by default): potential-based reward shaping
// (Ng, Harada & Russell 1999), r' = r + gamma * Phi(s') - Phi(s) with
// Phi(s) = scale * (0.5 v^2 + 0.0025 sin(3x) / 3), the car's mechanical energy per unit mass in
// Gymnasium's units (gravity 0.0025, height ~ sin(3x)/3), and Phi = 0 at termination so that
// shaping leaves the optimal policy unchanged.
#pragma once
#include "core/params.hpp"
#include "envs/env.hpp"

namespace erts::envs::classic {

struct MountainCarConfig {
  int max_episode_steps = 200;  // registered default of MountainCar-v0
  bool reward_shaping = false;  // off: exactly Gymnasium's reward
  double shaping_scale = 100.0; // Phi's scale; 100 puts Phi's range (~0.33) near the -1 reward
  double shaping_gamma = 0.99;  // must equal the agent's discount (checked by the study engine)
  static Schema schema();
  static MountainCarConfig from(const ParamSet& p);
};

class MountainCar final : public Env {
 public:
  explicit MountainCar(const MountainCarConfig& cfg = {});

  // The shaping potential of state (position, velocity); 0 without shaping.
  double potential(double position, double velocity) const;
  double position() const { return pos_; }
  double velocity() const { return vel_; }
  void set_state(double position, double velocity) { pos_ = position, vel_ = velocity; }

 protected:
  void do_reset(rng::Generator& np_random, std::span<float> obs) override;
  StepResult do_step_discrete(int a, std::span<float> obs) override;

 private:
  MountainCarConfig cfg_;
  double pos_ = 0.0, vel_ = 0.0;
};

}  // namespace erts::envs::classic
