// CartPole-v1, following gymnasium/envs/classic_control/cartpole.py at Gymnasium 3f0476a8c
// (CartPoleEnv, lines 119-246). State in float64 as the python keeps it (np.float64 array),
// observation the float32 cast of it. Extensions (not in Gymnasium): `dt` (Gymnasium's tau)
// and integrator = cvode, which integrates the same equations of motion with CVODE.
#pragma once
#include <memory>
#include <optional>

#include "envs/classic/integrator.hpp"
#include "envs/env.hpp"

namespace erts::envs::classic {

struct CartPoleConfig {
  int max_episode_steps = 500;  // registered default of CartPole-v1
  // euler (Gymnasium's kinematics_integrator default), semi-implicit-euler, cvode; dt = tau.
  IntegratorConfig ode{Integrator::Euler, 0.02, 1e-8, 1e-10};
  static Schema schema();
  static CartPoleConfig from(const ParamSet& p);
};

class CartPole final : public Env {
 public:
  explicit CartPole(const CartPoleConfig& cfg = {});

  // The continuous equations of motion (cartpole.py:171-183), y = (x, x_dot, theta,
  // theta_dot), u = the force [N]: dy/dt = (x_dot, xacc, theta_dot, thetaacc).
  static void derivs(const double* y, double force, double* dydt);

  const double* state() const { return s_; }  // for tests: the float64 state
  void set_state(const double* s) {
    for (int i = 0; i < 4; ++i) s_[i] = s[i];
  }

 protected:
  void do_reset(rng::Generator& np_random, std::span<float> obs) override;
  StepResult do_step_discrete(int a, std::span<float> obs) override;

 private:
  CartPoleConfig cfg_;
  double s_[4] = {};
  std::unique_ptr<CvodeIntegrator> cvode_;  // only with integrator = cvode
};

}  // namespace erts::envs::classic
