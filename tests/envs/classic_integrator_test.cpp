// The `integrator` and `dt` options of CartPole, Acrobot and Pendulum. Over a fixed horizon with
// a piecewise-constant control and the clips inactive, the default fixed-step scheme's error
// against a tight CVODE reference shrinks with dt at its order (Euler ~2x, RK4 ~16x per
// halving), and CVODE's own error falls as its tolerance drops.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "envs/classic/acrobot.hpp"
#include "envs/classic/cartpole.hpp"
#include "envs/classic/pendulum.hpp"

namespace {
using namespace erts::envs::classic;

IntegratorConfig ode(Integrator i, double dt, double rtol = 1e-8, double atol = 1e-10) {
  return {i, dt, rtol, atol};
}

// Runs `env` from state s0 for horizon T with control(t) held on each interval (the control
// switches on a grid every dt divides); returns the final state.
template <class E, class Control>
std::vector<double> run(E& env, const std::vector<double>& s0, double dt, double T, Control u) {
  std::vector<float> obs(env.observation_space().flat_size());
  env.reset(0, obs);
  env.set_state(s0.data());
  const int n = static_cast<int>(std::lround(T / dt));
  for (int k = 0; k < n; ++k) u(env, k * dt, obs);
  const int dim = static_cast<int>(s0.size());
  return std::vector<double>(env.state(), env.state() + dim);
}

double max_err(const std::vector<double>& a, const std::vector<double>& b) {
  double e = 0;
  for (std::size_t i = 0; i < a.size(); ++i) e = std::max(e, std::fabs(a[i] - b[i]));
  return e;
}

// CartPole: push right for the first 0.2 s, then left; pole stays near upright.
auto cartpole_u = [](CartPole& e, double t, std::vector<float>& obs) {
  e.step(t < 0.2 - 1e-9 ? 1 : 0, obs);
};

CartPole cartpole(Integrator i, double dt, double rtol = 1e-12, double atol = 1e-14) {
  CartPoleConfig c;
  c.ode = ode(i, dt, rtol, atol);
  return CartPole(c);
}

TEST(CartPoleIntegrator, EulerErrorHalvesWithDt) {
  const std::vector<double> s0{0.0, 0.0, 0.02, 0.0};
  const double T = 0.4;
  auto ref_env = cartpole(Integrator::Cvode, 0.02);
  const auto ref = run(ref_env, s0, 0.02, T, cartpole_u);
  for (Integrator scheme : {Integrator::Euler, Integrator::SemiImplicitEuler}) {
    auto e1 = cartpole(scheme, 0.01), e2 = cartpole(scheme, 0.005);
    const double err1 = max_err(run(e1, s0, 0.01, T, cartpole_u), ref);
    const double err2 = max_err(run(e2, s0, 0.005, T, cartpole_u), ref);
    const double ratio = err1 / err2;
    std::printf("CartPole %s: err(dt=0.01) %.3g, err(dt=0.005) %.3g, ratio %.2f\n",
                scheme == Integrator::Euler ? "euler" : "semi-implicit", err1, err2, ratio);
    EXPECT_GT(err1, 1e-6);
    EXPECT_GT(ratio, 1.7);
    EXPECT_LT(ratio, 2.3);
  }
}

TEST(CartPoleIntegrator, CvodeAgreesWithItselfAcrossDtAndConverges) {
  const std::vector<double> s0{0.0, 0.0, 0.02, 0.0};
  const double T = 0.4;
  auto ref_env = cartpole(Integrator::Cvode, 0.02);
  const auto ref = run(ref_env, s0, 0.02, T, cartpole_u);
  auto half = cartpole(Integrator::Cvode, 0.01);
  EXPECT_LT(max_err(run(half, s0, 0.01, T, cartpole_u), ref), 1e-10);
  double prev = INFINITY;
  for (double tol : {1e-3, 1e-5, 1e-7, 1e-9}) {
    auto e = cartpole(Integrator::Cvode, 0.02, tol, tol * 1e-2);
    const double err = max_err(run(e, s0, 0.02, T, cartpole_u), ref);
    std::printf("CartPole cvode rtol %.0e: err %.3g\n", tol, err);
    EXPECT_LT(err, prev);
    prev = err;
  }
  EXPECT_LT(prev, 1e-7);
}

// Acrobot: torque +1 for 0.6 s then -1 for 0.6 s from a small swing; the velocity bounds
// (4 pi, 9 pi) and the angle wrap stay inactive.
auto acrobot_u = [](Acrobot& e, double t, std::vector<float>& obs) {
  e.step(t < 0.6 - 1e-9 ? 2 : 0, obs);
};
Acrobot acrobot(Integrator i, double dt, double rtol = 1e-12, double atol = 1e-14) {
  AcrobotConfig c;
  c.ode = ode(i, dt, rtol, atol);
  return Acrobot(c);
}

TEST(AcrobotIntegrator, Rk4ErrorFallsSixteenfoldWithHalvedDt) {
  const std::vector<double> s0{0.05, -0.03, 0.0, 0.0};
  const double T = 1.2;
  auto ref_env = acrobot(Integrator::Cvode, 0.2);
  const auto ref = run(ref_env, s0, 0.2, T, acrobot_u);
  ASSERT_LT(std::fabs(ref[0]), 3.0);  // no wrap
  auto e1 = acrobot(Integrator::RK4, 0.1), e2 = acrobot(Integrator::RK4, 0.05);
  const double err1 = max_err(run(e1, s0, 0.1, T, acrobot_u), ref);
  const double err2 = max_err(run(e2, s0, 0.05, T, acrobot_u), ref);
  const double ratio = err1 / err2;
  std::printf("Acrobot rk4: err(dt=0.1) %.3g, err(dt=0.05) %.3g, ratio %.2f\n", err1, err2, ratio);
  EXPECT_GT(err2, 1e-10);  // well above the reference's own error
  EXPECT_GT(ratio, 12.0);
  EXPECT_LT(ratio, 20.0);
}

TEST(AcrobotIntegrator, CvodeErrorFallsWithTolerance) {
  const std::vector<double> s0{0.05, -0.03, 0.0, 0.0};
  const double T = 1.2;
  auto ref_env = acrobot(Integrator::Cvode, 0.2);
  const auto ref = run(ref_env, s0, 0.2, T, acrobot_u);
  double prev = INFINITY;
  for (double tol : {1e-3, 1e-5, 1e-7, 1e-9}) {
    auto e = acrobot(Integrator::Cvode, 0.2, tol, tol * 1e-2);
    const double err = max_err(run(e, s0, 0.2, T, acrobot_u), ref);
    std::printf("Acrobot cvode rtol %.0e: err %.3g\n", tol, err);
    EXPECT_LT(err, prev);
    prev = err;
  }
  EXPECT_LT(prev, 1e-7);
}

// Pendulum: torque +1 then -1 from near the bottom; |thdot| stays far below the clip at 8.
auto pendulum_u = [](Pendulum& e, double t, std::vector<float>& obs) {
  const float a = t < 0.5 - 1e-9 ? 1.0f : -1.0f;
  e.step(std::span<const float>(&a, 1), obs);
};
Pendulum pendulum(Integrator i, double dt, double rtol = 1e-12, double atol = 1e-14) {
  PendulumConfig c;
  c.ode = ode(i, dt, rtol, atol);
  return Pendulum(c);
}

TEST(PendulumIntegrator, SemiImplicitEulerErrorHalvesWithDt) {
  const std::vector<double> s0{3.0, 0.0};
  const double T = 1.0;
  auto ref_env = pendulum(Integrator::Cvode, 0.05);
  const auto ref = run(ref_env, s0, 0.05, T, pendulum_u);
  ASSERT_LT(std::fabs(ref[1]), 7.0);
  auto e1 = pendulum(Integrator::SemiImplicitEuler, 0.01),
       e2 = pendulum(Integrator::SemiImplicitEuler, 0.005);
  const double err1 = max_err(run(e1, s0, 0.01, T, pendulum_u), ref);
  const double err2 = max_err(run(e2, s0, 0.005, T, pendulum_u), ref);
  std::printf("Pendulum semi-implicit: err %.3g, %.3g, ratio %.2f\n", err1, err2, err1 / err2);
  EXPECT_GT(err1 / err2, 1.7);
  EXPECT_LT(err1 / err2, 2.3);
  double prev = INFINITY;
  for (double tol : {1e-3, 1e-5, 1e-7}) {
    auto e = pendulum(Integrator::Cvode, 0.05, tol, tol * 1e-2);
    const double err = max_err(run(e, s0, 0.05, T, pendulum_u), ref);
    EXPECT_LT(err, prev);
    prev = err;
  }
}

TEST(Integrators, DefaultsAreGymnasiumsAndCvodeIsAChoice) {
  EXPECT_EQ(CartPoleConfig{}.ode.integrator, Integrator::Euler);
  EXPECT_EQ(CartPoleConfig{}.ode.dt, 0.02);
  EXPECT_EQ(AcrobotConfig{}.ode.integrator, Integrator::RK4);
  EXPECT_EQ(AcrobotConfig{}.ode.dt, 0.2);
  EXPECT_EQ(PendulumConfig{}.ode.integrator, Integrator::SemiImplicitEuler);
  EXPECT_EQ(PendulumConfig{}.ode.dt, 0.05);
  auto s = CartPoleConfig::schema();
  auto it = std::find_if(s.begin(), s.end(), [](auto& p) { return p.name == "integrator"; });
  ASSERT_NE(it, s.end());
  EXPECT_EQ(it->def, "euler");
  EXPECT_EQ(it->choices, (std::vector<std::string>{"euler", "semi-implicit-euler", "cvode"}));
}

}  // namespace
