#include "envs/classic/pendulum.hpp"

#include <algorithm>
#include <cmath>

#include "envs/classic/common.hpp"
#include "envs/classic/numpy_math.hpp"

namespace erts::envs::classic {
namespace {
// pendulum.py:102-108 (g is the constructor's default 10.0)
constexpr double kMaxSpeed = 8;
constexpr float kMaxTorque = 2.0f;
constexpr double kG = 10.0;
constexpr double kM = 1.0;
constexpr double kL = 1.0;

// pendulum.py:281-282: ((x + pi) % (2 pi)) - pi, numpy's float64 remainder.
inline double angle_normalize(double x) { return py_mod(x + M_PI, 2 * M_PI) - M_PI; }

inline void write_obs(const double* s, std::span<float> obs) {
  // pendulum.py:169-171
  obs[0] = static_cast<float>(np::cos(s[0]));
  obs[1] = static_cast<float>(np::sin(s[0]));
  obs[2] = static_cast<float>(s[1]);
}
}  // namespace

Schema PendulumConfig::schema() {
  Schema s{max_episode_steps_spec(200)};
  for (auto& p : integrator_specs({"semi-implicit-euler"}, 0.05,
                                  "seconds per step (Gymnasium's dt, 0.05)"))
    s.push_back(p);
  return s;
}

PendulumConfig PendulumConfig::from(const ParamSet& p) {
  PendulumConfig c;
  c.max_episode_steps = static_cast<int>(p.get_int("max_episode_steps"));
  c.ode = IntegratorConfig::from(p);
  return c;
}

Pendulum::Pendulum(const PendulumConfig& cfg) : cfg_(cfg) {
  id_ = "Pendulum-v1";
  obs_space_.shape = {3};  // pendulum.py:117-124
  obs_space_.low = {-1.0, -1.0, -kMaxSpeed};
  obs_space_.high = {1.0, 1.0, kMaxSpeed};
  act_space_.shape = {1};
  act_space_.low = {-kMaxTorque};
  act_space_.high = {kMaxTorque};
  max_episode_steps_ = cfg.max_episode_steps;
  if (cfg_.ode.integrator == Integrator::Cvode)
    cvode_ = std::make_unique<CvodeIntegrator>(2, &Pendulum::derivs, cfg_.ode.rtol, cfg_.ode.atol);
}

void Pendulum::derivs(const double* y, double u, double* dydt) {
  dydt[0] = y[1];
  dydt[1] = 3 * kG / (2 * kL) * np::sin(y[0]) + 3.0 / (kM * (kL * kL)) * u;
}

void Pendulum::do_reset(rng::Generator& np_random, std::span<float> obs) {
  // pendulum.py:150-162: uniform(low=-[pi, 1], high=[pi, 1]), one draw per element in order.
  s_[0] = np_random.uniform(-M_PI, M_PI);
  s_[1] = np_random.uniform(-1.0, 1.0);
  write_obs(s_, obs);
}

StepResult Pendulum::do_step_continuous(std::span<const float> a, std::span<float> obs) {
  const double th = s_[0], thdot = s_[1];
  const double dt = cfg_.ode.dt;
  const double u = std::min(std::max(a[0], -kMaxTorque), kMaxTorque);  // pendulum.py:134
  // pendulum.py:136 under numpy 1.24: np.float64 ** 2 is libm pow (scalar math); u ** 2
  // (np.float32 ** int) is promoted to float64 by the power ufunc: float64 pow of the float32
  // value, whose square is exact in float64, taken here as u * u (on AVX512_SKX numpy's loop is
  // SVML's pow, assumed exact on squares, not ported); the sum is left to right.
  // A 1-ulp reward difference seen with full-precision actions is not in this expression:
  // it is np.sin in the dynamics below, SVML's on AVX512_SKX (the recordings, and erts) but
  // libm's on CPUs without AVX-512, which moves the float64 state by ulps
  // (tests/envs/classic_box_action_reward_test.cpp reproduces that value that way).
  const double costs = np::pow2(angle_normalize(th)) + 0.1 * np::pow2(thdot) + 0.001 * (u * u);
  if (cfg_.ode.integrator == Integrator::Cvode) {
    cvode_->advance(s_, u, dt);
    s_[1] = std::min(std::max(s_[1], -kMaxSpeed), kMaxSpeed);
  } else {  // pendulum.py:138-140
    double newthdot = thdot + (3 * kG / (2 * kL) * np::sin(th) + 3.0 / (kM * (kL * kL)) * u) * dt;
    newthdot = std::min(std::max(newthdot, -kMaxSpeed), kMaxSpeed);
    s_[0] = th + newthdot * dt;
    s_[1] = newthdot;
  }
  write_obs(s_, obs);
  StepResult r;
  r.reward = r.true_reward = -costs;
  return r;
}

}  // namespace erts::envs::classic
