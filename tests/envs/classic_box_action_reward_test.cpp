// The Box-action classic envs (Pendulum-v1, MountainCarContinuous-v0) driven with
// full-precision float32 actions, each reward checked bit for bit against a reference written
// here from Gymnasium's expression (3f0476a8c) with numpy 1.24's promotions spelled out.
//
// Honesty note: the recorded test data (tests/data) has no Gymnasium recording with full-precision actions (the
// recorded rollouts use actions rounded to six decimals). The only Gymnasium value for
// full-precision actions is one step recorded by hand (Pendulum-v1, reset(seed=7), step 23),
// and that one was produced on a CPU where numpy 1.24 computes float64 np.sin with libm
// rather than with SVML (see
// PendulumHandRecording.StepTwentyThree below): the references here are therefore evaluations of Gymnasium's
// expressions, not Gymnasium's own numbers, except where a recording is named.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "envs/classic/continuous_mountain_car.hpp"
#include "envs/classic/numpy_math.hpp"
#include "envs/classic/pendulum.hpp"
#include "envs/rng/generator.hpp"
#include "gymnasium_data.hpp"

namespace {
using erts::envs::StepResult;
using erts::envs::classic::ContinuousMountainCar;
using erts::envs::classic::Pendulum;
using erts::rng::Generator;
namespace td = erts::testdata;

// libm's pow(x, 2), kept from being folded into x * x.
double libm_pow2(double x) {
  static volatile double two = 2.0;
  return std::pow(x, two);
}

// Python's float % (numpy 1.24 npy_divmod, float64): fmod, then moved into the divisor's sign.
double floored_mod(double a, double b) {
  double m = std::fmod(a, b);
  if (m != 0.0) {
    if ((b < 0) != (m < 0)) m += b;
  } else {
    m = std::copysign(0.0, b);
  }
  return m;
}

// pendulum.py:132-136, costs for the float64 state (th, thdot) and the float32 action.
double pendulum_costs_reference(double th, double thdot, float action) {
  // u = np.clip(u, -max_torque, max_torque)[0]: the action is a float32 array and the bounds
  // Python floats, so value-based casting keeps the clip in float32 (clipping is exact);
  // [0] makes u an np.float32 scalar.
  const float u = std::min(std::max(action, -2.0f), 2.0f);
  // angle_normalize(th): th is np.float64 (unpacked from the float64 state array).
  //   th + np.pi                -> np.float64 + Python float: float64 add.
  //   (...) % (2 * np.pi)       -> 2 * np.pi is a Python float (exact doubling); np.float64 %
  //                                Python float is numpy's scalar remainder: npy_divmod.
  //   (...) - np.pi             -> float64 subtract.
  const double an = floored_mod(th + M_PI, 2 * M_PI) - M_PI;
  // angle_normalize(th) ** 2: np.float64 ** Python int. int64 -> float64 is a safe cast, so
  // numpy's scalar math converts 2 to 2.0 and calls npy_pow, i.e. libm pow.
  const double a = libm_pow2(an);
  // 0.1 * thdot**2: thdot ** 2 as above (libm pow), then Python float * np.float64: float64.
  const double b = 0.1 * libm_pow2(thdot);
  // 0.001 * (u**2): np.float32 ** Python int. int64 -> float32 is not a safe cast, so scalar
  // math defers (PROMOTION_REQUIRED) to the power ufunc, whose legacy promotion of two scalars
  // is promote_types(float32, int64) = float64: pow(double(u), 2.0) in float64 (not float32).
  // The square of a float32 is exact in float64 (24 + 24 significand bits <= 53), so a pow that
  // is exact on exactly representable results gives double(u) * double(u); that is what this
  // uses. (numpy's float64 power loop is SVML's __svml_pow8 on AVX512_SKX, libm elsewhere;
  // SVML's pow is not ported here, so its exactness on squares is assumed, not verified.)
  const double c = 0.001 * (double(u) * double(u));
  // a + b + c: Python evaluates left to right, (a + b) + c, every term float64.
  return (a + b) + c;
}

// pendulum.py:138-140 with a chosen float64 sin: the new state.
template <class Sin>
void pendulum_dynamics_reference(double* s, float action, Sin sin64) {
  const float u = std::min(std::max(action, -2.0f), 2.0f);
  // 3 * g / (2 * l) = 15.0 (Python floats); * np.sin(th) float64.
  // 3.0 / (m * l**2) * u = 3.0 * np.float32: Python float with np.float32 defers to the
  // multiply ufunc, promote_types(float32, float64) = float64: 3.0 * double(u).
  // (... + ...) * dt, thdot + ...: float64 throughout.
  double newthdot = s[1] + (15.0 * sin64(s[0]) + 3.0 * double(u)) * 0.05;
  newthdot = std::min(std::max(newthdot, -8.0), 8.0);  // np.clip on a float64 scalar
  s[0] = s[0] + newthdot * 0.05;
  s[1] = newthdot;
}

// The hand-recorded step's action sequence: action_space.seed(7) then sample() per step.
// Box.sample on a bounded float32 box: np_random.uniform(low, high, size=shape) in float64
// (low -2.0, high 2.0), then astype(float32).
std::vector<float> hand_recorded_actions(int n) {
  Generator g(7);
  std::vector<float> a(n);
  for (float& x : a) x = static_cast<float>(g.uniform(-2.0, 2.0));
  return a;
}

TEST(PendulumHandRecording, StepTwentyThree) {
  // reset(seed=7), actions from action_space.seed(7): the hand-recorded step-23 action.
  const auto actions = hand_recorded_actions(24);
  ASSERT_EQ(double(actions[23]), -1.8242319822311401);

  Pendulum env;
  std::vector<float> obs(3);
  env.reset(7, obs);
  // A reference trajectory with numpy 1.24's float64 sin/cos on a CPU without AVX512_SKX:
  // there numpy's DOUBLE_sin / DOUBLE_cos loops (loops_umath_fp.dispatch.c.src) fall back to
  // npy_sin / npy_cos, libm's. On AVX512_SKX (the recordings' machine) they are SVML's, which
  // erts reproduces (envs/classic/numpy_math.hpp).
  double libm_state[2] = {env.state()[0], env.state()[1]};
  double erts_r23 = 0, libm_r23 = 0;
  for (int t = 0; t <= 23; ++t) {
    SCOPED_TRACE("step " + std::to_string(t));
    const double libm_costs = pendulum_costs_reference(libm_state[0], libm_state[1], actions[t]);
    pendulum_dynamics_reference(libm_state, actions[t], [](double x) { return std::sin(x); });
    const StepResult r = env.step(std::span<const float>(&actions[t], 1), obs);
    // The float32 observations agree although the float64 states differ in the last bits:
    // the observations stay identical, as recorded.
    EXPECT_EQ(obs[0], static_cast<float>(std::cos(libm_state[0])));
    EXPECT_EQ(obs[1], static_cast<float>(std::sin(libm_state[0])));
    EXPECT_EQ(obs[2], static_cast<float>(libm_state[1]));
    erts_r23 = r.reward;
    libm_r23 = -libm_costs;
  }
  // The hand-recorded Gymnasium value (printed with %.17g), reproduced bit for bit by Gymnasium's
  // expressions once np.sin is libm's: the one ulp is in the state (np.sin in the dynamics),
  // not in the cost expression, which erts evaluates as Gymnasium does.
  EXPECT_EQ(libm_r23, -0.4473827828232019);
  // erts follows numpy on AVX512_SKX, the machine all recordings come from (every recorded
  // Pendulum reward matches bit for bit, below). This value is erts's, not a recording.
  EXPECT_EQ(erts_r23, -0.44738278282320193);
  EXPECT_EQ(erts_r23, std::nextafter(libm_r23, -1.0));  // one ulp apart
}

// Every recorded Pendulum step, observations and rewards compared with ==, not within 1e-6.
TEST(PendulumHandRecording, PendulumRecordingsStillBitExact) {
  int steps = 0;
  for (const auto& rec : td::load_jsonl("Pendulum-v1.jsonl")) {
    Pendulum env;
    std::vector<float> obs(3);
    env.reset(rec["seed"].get<std::uint64_t>(), obs);
    for (int i = 0; i < 3; ++i) ASSERT_EQ(obs[i], rec["reset_obs"][i].get<float>());
    for (std::size_t t = 0; t < rec["actions"].size(); ++t) {
      const float a = static_cast<float>(rec["actions"][t][0].get<double>());
      const StepResult r = env.step(std::span<const float>(&a, 1), obs);
      for (int i = 0; i < 3; ++i) ASSERT_EQ(obs[i], rec["obs"][t][i].get<float>()) << t;
      ASSERT_EQ(r.reward, rec["rewards"][t].get<double>()) << t;
      ++steps;
    }
  }
  EXPECT_EQ(steps, 1000);
}

TEST(BoxActionReward, PendulumFullPrecisionActions) {
  // Full-precision float32 actions (no six-decimal rounding), inside the box as sample() draws
  // them and, from a second stream, up to 25% beyond it so that np.clip is exercised.
  int steps = 0, clipped = 0;
  for (std::uint64_t seed : {0u, 7u, 42u, 123u}) {
    Pendulum env;
    std::vector<float> obs(3);
    env.reset(seed, obs);
    Generator g(seed + 1000);
    for (int t = 0; t < 200; ++t) {
      const double lim = t % 2 ? 2.0 : 2.5;
      const float a = static_cast<float>(g.uniform(-lim, lim));
      clipped += std::fabs(a) > 2.0f;
      const double th = env.state()[0], thdot = env.state()[1];
      const StepResult r = env.step(std::span<const float>(&a, 1), obs);
      ASSERT_EQ(r.reward, -pendulum_costs_reference(th, thdot, a)) << "seed " << seed << " t " << t;
      ++steps;
    }
  }
  EXPECT_EQ(steps, 800);
  EXPECT_GT(clipped, 0);
}

TEST(BoxActionReward, MountainCarContinuousFullPrecisionActions) {
  // An energy-pumping controller with full-precision float32 magnitudes, some beyond the box
  // (the reward uses the unclipped action), so that episodes reach the goal (+100) too.
  int steps = 0, goals = 0, out_of_box = 0;
  for (std::uint64_t seed : {0u, 1u, 2u, 3u}) {
    ContinuousMountainCar env;
    std::vector<float> obs(2);
    env.reset(seed, obs);
    Generator g(seed + 2000);
    for (int t = 0; t < 999; ++t) {
      const double mag = g.uniform(0.3, 1.3);
      const float a = static_cast<float>(obs[1] >= 0 ? mag : -mag);
      out_of_box += std::fabs(a) > 1.0f;
      const StepResult r = env.step(std::span<const float>(&a, 1), obs);
      // continuous_mountain_car.py:173-176:
      //   reward = 0                      -> Python int
      //   if terminated: reward = 100.0   -> Python float
      //   reward -= math.pow(action[0], 2) * 0.1
      //     action[0] is np.float32 (unclipped); math.pow takes its float64 value and calls
      //     libm pow (exact for the square of a float32); * 0.1 float64; int 0 - float -> float.
      double ref = r.terminated ? 100.0 : 0.0;
      ref -= libm_pow2(double(a)) * 0.1;
      ASSERT_EQ(r.reward, ref) << "seed " << seed << " t " << t;
      ++steps;
      if (r.terminated) {
        ++goals;
        break;
      }
    }
  }
  EXPECT_GT(steps, 0);
  EXPECT_EQ(goals, 4);
  EXPECT_GT(out_of_box, 0);
}

}  // namespace
