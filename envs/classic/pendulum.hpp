// Pendulum-v1, following gymnasium/envs/classic_control/pendulum.py at Gymnasium 3f0476a8c
// (PendulumEnv, lines 102-171, angle_normalize 281-282). The state stays float64; the torque
// is the float32 action clipped in float32 (np.clip on a float32 array), then promoted to
// float64 in the arithmetic (numpy 1.24: np.float32 scalar * Python float -> float64).
// Extensions: `dt` and integrator = cvode (the same ODE th'' = 3g/(2l) sin th + 3/(m l^2) u,
// the speed clip applied at each interval's end).
#pragma once
#include <memory>

#include "envs/classic/integrator.hpp"
#include "envs/env.hpp"

namespace erts::envs::classic {

struct PendulumConfig {
  int max_episode_steps = 200;  // registered default of Pendulum-v1
  // semi-implicit-euler (Gymnasium's update, pendulum.py:138-140) or cvode; dt 0.05.
  IntegratorConfig ode{Integrator::SemiImplicitEuler, 0.05, 1e-8, 1e-10};
  static Schema schema();
  static PendulumConfig from(const ParamSet& p);
};

class Pendulum final : public Env {
 public:
  explicit Pendulum(const PendulumConfig& cfg = {});

  // y = (th, thdot), u = torque: dy/dt = (thdot, 3g/(2l) sin th + 3/(m l^2) u).
  static void derivs(const double* y, double u, double* dydt);
  const double* state() const { return s_; }
  void set_state(const double* s) { s_[0] = s[0], s_[1] = s[1]; }

 protected:
  void do_reset(rng::Generator& np_random, std::span<float> obs) override;
  StepResult do_step_continuous(std::span<const float> a, std::span<float> obs) override;

 private:
  PendulumConfig cfg_;
  double s_[2] = {};
  std::unique_ptr<CvodeIntegrator> cvode_;
};

}  // namespace erts::envs::classic
