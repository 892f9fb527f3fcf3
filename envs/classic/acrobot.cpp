#include "envs/classic/acrobot.hpp"

#include <algorithm>
#include <cmath>

#include "envs/classic/common.hpp"
#include "envs/classic/numpy_math.hpp"

namespace erts::envs::classic {
namespace {
// acrobot.py:147-160
constexpr double kMaxVel1 = 4 * M_PI;
constexpr double kMaxVel2 = 9 * M_PI;
constexpr double kAvailTorque[3] = {-1.0, 0.0, +1.0};

// acrobot.py:375-393
inline double wrap(double x, double m, double M) {
  const double diff = M - m;
  while (x > M) x = x - diff;
  while (x < m) x = x + diff;
  return x;
}
// acrobot.py:396-412: min(max(x, m), M)
inline double bound(double x, double m, double M) { return std::min(std::max(x, m), M); }

// acrobot.py:415-461 with t = [0, dt]: one classical RK4 step, element for element as numpy
// evaluates y0 + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4).
inline void rk4_step(double* y, double a, double dt) {
  const double dt2 = dt / 2.0;
  double k1[4], k2[4], k3[4], k4[4], tmp[4];
  Acrobot::derivs(y, a, k1);
  for (int i = 0; i < 4; ++i) tmp[i] = y[i] + dt2 * k1[i];
  Acrobot::derivs(tmp, a, k2);
  for (int i = 0; i < 4; ++i) tmp[i] = y[i] + dt2 * k2[i];
  Acrobot::derivs(tmp, a, k3);
  for (int i = 0; i < 4; ++i) tmp[i] = y[i] + dt * k3[i];
  Acrobot::derivs(tmp, a, k4);
  for (int i = 0; i < 4; ++i) y[i] = y[i] + dt / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
}

inline void write_obs(const double* s, std::span<float> obs) {
  // acrobot.py:232-237
  obs[0] = static_cast<float>(np::cos(s[0]));
  obs[1] = static_cast<float>(np::sin(s[0]));
  obs[2] = static_cast<float>(np::cos(s[1]));
  obs[3] = static_cast<float>(np::sin(s[1]));
  obs[4] = static_cast<float>(s[2]);
  obs[5] = static_cast<float>(s[3]);
}
}  // namespace

Schema AcrobotConfig::schema() {
  Schema s{max_episode_steps_spec(500)};
  for (auto& p : integrator_specs({"rk4"}, 0.2, "seconds per step (Gymnasium's dt, 0.2)"))
    s.push_back(p);
  return s;
}

AcrobotConfig AcrobotConfig::from(const ParamSet& p) {
  AcrobotConfig c;
  c.max_episode_steps = static_cast<int>(p.get_int("max_episode_steps"));
  c.ode = IntegratorConfig::from(p);
  return c;
}

Acrobot::Acrobot(const AcrobotConfig& cfg) : cfg_(cfg) {
  id_ = "Acrobot-v1";
  obs_space_.shape = {6};  // acrobot.py:177-181, float32 bounds
  obs_space_.high = {1.0, 1.0, 1.0, 1.0, f32(kMaxVel1), f32(kMaxVel2)};
  for (double h : obs_space_.high) obs_space_.low.push_back(-h);
  act_space_.discrete = true;
  act_space_.n = 3;
  max_episode_steps_ = cfg.max_episode_steps;
  if (cfg_.ode.integrator == Integrator::Cvode)
    cvode_ = std::make_unique<CvodeIntegrator>(4, &Acrobot::derivs, cfg_.ode.rtol, cfg_.ode.atol);
}

void Acrobot::derivs(const double* y, double a, double* dydt) {
  // acrobot.py:245-279, operation order as Python evaluates it. numpy's cos/sin; v**2 on the
  // np.float64 state is libm pow (np::pow2); the constants' **2 are exact.
  constexpr double m1 = 1.0, m2 = 1.0, l1 = 1.0, lc1 = 0.5, lc2 = 0.5, I1 = 1.0, I2 = 1.0;
  constexpr double g = 9.8;
  const double theta1 = y[0], theta2 = y[1], dtheta1 = y[2], dtheta2 = y[3];
  const double c2 = np::cos(theta2), s2 = np::sin(theta2);
  const double d1 = m1 * (lc1 * lc1) + m2 * ((l1 * l1) + (lc2 * lc2) + 2 * l1 * lc2 * c2) + I1 + I2;
  const double d2 = m2 * ((lc2 * lc2) + l1 * lc2 * c2) + I2;
  const double phi2 = m2 * lc2 * g * np::cos(theta1 + theta2 - M_PI / 2.0);
  const double phi1 = -m2 * l1 * lc2 * np::pow2(dtheta2) * s2 -
                      2 * m2 * l1 * lc2 * dtheta2 * dtheta1 * s2 +
                      (m1 * lc1 + m2 * l1) * g * np::cos(theta1 - M_PI / 2) + phi2;
  const double ddtheta2 = (a + d2 / d1 * phi1 - m2 * l1 * lc2 * np::pow2(dtheta1) * s2 - phi2) /
                          (m2 * (lc2 * lc2) + I2 - np::pow2(d2) / d1);
  const double ddtheta1 = -(d2 * ddtheta2 + phi1) / d1;
  dydt[0] = dtheta1;
  dydt[1] = dtheta2;
  dydt[2] = ddtheta1;
  dydt[3] = ddtheta2;
}

void Acrobot::do_reset(rng::Generator& np_random, std::span<float> obs) {
  // acrobot.py:189-198: uniform(-0.1, 0.1, size=(4,)).astype(np.float32)
  for (double& v : s_) v = f32(np_random.uniform(-0.1, 0.1));
  write_obs(s_, obs);
}

StepResult Acrobot::do_step_discrete(int a, std::span<float> obs) {
  const double torque = kAvailTorque[a];  // acrobot.py:205 (torque_noise_max is 0)
  if (cfg_.ode.integrator == Integrator::Cvode)
    cvode_->advance(s_, torque, cfg_.ode.dt);
  else
    rk4_step(s_, torque, cfg_.ode.dt);  // acrobot.py:217
  // acrobot.py:219-222
  s_[0] = wrap(s_[0], -M_PI, M_PI);
  s_[1] = wrap(s_[1], -M_PI, M_PI);
  s_[2] = bound(s_[2], -kMaxVel1, kMaxVel1);
  s_[3] = bound(s_[3], -kMaxVel2, kMaxVel2);
  write_obs(s_, obs);
  StepResult r;
  r.terminated = -np::cos(s_[0]) - np::cos(s_[1] + s_[0]) > 1.0;  // acrobot.py:239-242
  r.reward = r.true_reward = r.terminated ? 0.0 : -1.0;              // acrobot.py:224
  return r;
}

}  // namespace erts::envs::classic
