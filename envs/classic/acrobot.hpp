// Acrobot-v1, following gymnasium/envs/classic_control/acrobot.py at Gymnasium 3f0476a8c
// (AcrobotEnv, lines 172-279; wrap 375-393, bound 396-412, rk4 415-461), "book" dynamics. The
// reset state is float32 (line 196), promoted to float64 by np.append in the first step; from
// then on float64. One RK4 step spans each control interval, as rk4(..., [0, dt]) does.
// Extensions: `dt` and integrator = cvode (the same _dsdt equations with CVODE; wrap and bound
// applied at each interval's end, as Gymnasium applies them after rk4).
#pragma once
#include <memory>

#include "envs/classic/integrator.hpp"
#include "envs/env.hpp"

namespace erts::envs::classic {

struct AcrobotConfig {
  int max_episode_steps = 500;  // registered default of Acrobot-v1
  IntegratorConfig ode{Integrator::RK4, 0.2, 1e-8, 1e-10};  // rk4 or cvode; dt 0.2
  static Schema schema();
  static AcrobotConfig from(const ParamSet& p);
};

class Acrobot final : public Env {
 public:
  explicit Acrobot(const AcrobotConfig& cfg = {});

  // _dsdt (acrobot.py:244-279): y = (theta1, theta2, dtheta1, dtheta2), torque a.
  static void derivs(const double* y, double a, double* dydt);
  const double* state() const { return s_; }
  void set_state(const double* s) {
    for (int i = 0; i < 4; ++i) s_[i] = s[i];
  }

 protected:
  void do_reset(rng::Generator& np_random, std::span<float> obs) override;
  StepResult do_step_discrete(int a, std::span<float> obs) override;

 private:
  AcrobotConfig cfg_;
  double s_[4] = {};
  std::unique_ptr<CvodeIntegrator> cvode_;
};

}  // namespace erts::envs::classic
