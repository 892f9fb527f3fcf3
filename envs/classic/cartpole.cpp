#include "envs/classic/cartpole.hpp"

#include <cmath>

#include "envs/classic/common.hpp"
#include "envs/classic/numpy_math.hpp"

namespace erts::envs::classic {
namespace {
// cartpole.py:123-136
constexpr double kGravity = 9.8;
constexpr double kMassCart = 1.0;
constexpr double kMassPole = 0.1;
constexpr double kTotalMass = kMassPole + kMassCart;
constexpr double kLength = 0.5;  // half the pole's length
constexpr double kPoleMassLength = kMassPole * kLength;
constexpr double kForceMag = 10.0;
constexpr double kThetaThreshold = 12 * 2 * M_PI / 360;  // cartpole.py:135
constexpr double kXThreshold = 2.4;

// The accelerations, operation for operation as cartpole.py:171-183 (float64 throughout;
// np.square(v) is v * v).
inline void accelerations(double theta, double theta_dot, double force, double& xacc,
                          double& thetaacc) {
  const double costheta = np::cos(theta);
  const double sintheta = np::sin(theta);
  const double temp = (force + kPoleMassLength * (theta_dot * theta_dot) * sintheta) / kTotalMass;
  thetaacc = (kGravity * sintheta - costheta * temp) /
             (kLength * (4.0 / 3.0 - kMassPole * (costheta * costheta) / kTotalMass));
  xacc = temp - kPoleMassLength * thetaacc * costheta / kTotalMass;
}
}  // namespace

Schema CartPoleConfig::schema() {
  Schema s{max_episode_steps_spec(500)};
  for (auto& p : integrator_specs({"euler", "semi-implicit-euler"}, 0.02,
                                  "seconds between state updates (Gymnasium's tau, 0.02)"))
    s.push_back(p);
  return s;
}

CartPoleConfig CartPoleConfig::from(const ParamSet& p) {
  CartPoleConfig c;
  c.max_episode_steps = static_cast<int>(p.get_int("max_episode_steps"));
  c.ode = IntegratorConfig::from(p);
  return c;
}

CartPole::CartPole(const CartPoleConfig& cfg) : cfg_(cfg) {
  id_ = "CartPole-v1";
  // cartpole.py:140-149: high = float32([2 x_threshold, inf, 2 theta_threshold, inf]).
  const double inf = INFINITY;
  obs_space_.shape = {4};
  obs_space_.high = {f32(kXThreshold * 2), inf, f32(kThetaThreshold * 2), inf};
  obs_space_.low = {-obs_space_.high[0], -inf, -obs_space_.high[2], -inf};
  act_space_.discrete = true;
  act_space_.n = 2;
  max_episode_steps_ = cfg.max_episode_steps;
  if (cfg_.ode.integrator == Integrator::Cvode)
    cvode_ = std::make_unique<CvodeIntegrator>(4, &CartPole::derivs, cfg_.ode.rtol, cfg_.ode.atol);
}

void CartPole::derivs(const double* y, double force, double* dydt) {
  double xacc, thetaacc;
  accelerations(y[2], y[3], force, xacc, thetaacc);
  dydt[0] = y[1];
  dydt[1] = xacc;
  dydt[2] = y[3];
  dydt[3] = thetaacc;
}

void CartPole::do_reset(rng::Generator& np_random, std::span<float> obs) {
  // cartpole.py:242: np_random.uniform(low=-0.05, high=0.05, size=(4,))
  for (int i = 0; i < 4; ++i) {
    s_[i] = np_random.uniform(-0.05, 0.05);
    obs[i] = static_cast<float>(s_[i]);
  }
}

// One fixed-step update of the float64 state. Built twice (GCC target_clones, chosen once at
// load time): with the FMA unit, np::sin / np::cos's std::fma become single instructions, and
// without it glibc's exact fma. Both give the same bits (fma is exactly rounded either way, and
// -ffp-contract=off forbids any other fusion); only the speed differs.
__attribute__((target_clones("fma", "default"))) void cartpole_fixed_step(double* s, double force,
                                                                         double tau,
                                                                         bool semi_implicit) {
  double x = s[0], x_dot = s[1], theta = s[2], theta_dot = s[3];
  double xacc, thetaacc;
  accelerations(theta, theta_dot, force, xacc, thetaacc);
  if (!semi_implicit) {  // cartpole.py:185-189
    x = x + tau * x_dot;
    x_dot = x_dot + tau * xacc;
    theta = theta + tau * theta_dot;
    theta_dot = theta_dot + tau * thetaacc;
  } else {  // cartpole.py:190-194
    x_dot = x_dot + tau * xacc;
    x = x + tau * x_dot;
    theta_dot = theta_dot + tau * thetaacc;
    theta = theta + tau * theta_dot;
  }
  s[0] = x, s[1] = x_dot, s[2] = theta, s[3] = theta_dot;
}

StepResult CartPole::do_step_discrete(int a, std::span<float> obs) {
  const double force = a == 1 ? kForceMag : -kForceMag;  // cartpole.py:170
  if (cfg_.ode.integrator == Integrator::Cvode)
    cvode_->advance(s_, force, cfg_.ode.dt);  // the same ODE, force held over the interval
  else
    cartpole_fixed_step(s_, force, cfg_.ode.dt, cfg_.ode.integrator == Integrator::SemiImplicitEuler);
  const double x = s_[0], theta = s_[2];
  for (int i = 0; i < 4; ++i) obs[i] = static_cast<float>(s_[i]);
  // cartpole.py:198-211; the reward is 1.0 on every step including the terminating one (the
  // steps_beyond_terminated branch is not ported: callers reset after the end, and the env
  // protocol refuses such steps).
  StepResult r;
  r.terminated = x < -kXThreshold || x > kXThreshold || theta < -kThetaThreshold ||
                 theta > kThetaThreshold;
  r.reward = r.true_reward = 1.0;
  return r;
}

}  // namespace erts::envs::classic
