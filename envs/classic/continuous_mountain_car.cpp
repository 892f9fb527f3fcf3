#include "envs/classic/continuous_mountain_car.hpp"

#include <algorithm>
#include <cmath>

#include "envs/classic/common.hpp"
#include "envs/classic/numpy_math.hpp"

namespace erts::envs::classic {
namespace {
// continuous_mountain_car.py:117-126
constexpr double kMinAction = -1.0;
constexpr double kMaxAction = 1.0;
constexpr double kMinPosition = -1.2;
constexpr double kMaxPosition = 0.6;
constexpr double kMaxSpeed = 0.07;
constexpr double kGoalPosition = 0.45;
constexpr double kGoalVelocity = 0.0;
constexpr double kPower = 0.0015;
}  // namespace

Schema ContinuousMountainCarConfig::schema() { return {max_episode_steps_spec(999)}; }

ContinuousMountainCarConfig ContinuousMountainCarConfig::from(const ParamSet& p) {
  ContinuousMountainCarConfig c;
  c.max_episode_steps = static_cast<int>(p.get_int("max_episode_steps"));
  return c;
}

ContinuousMountainCar::ContinuousMountainCar(const ContinuousMountainCarConfig& cfg) {
  id_ = "MountainCarContinuous-v0";
  obs_space_.shape = {2};  // :128-133, float32 bounds
  obs_space_.low = {f32(kMinPosition), f32(-kMaxSpeed)};
  obs_space_.high = {f32(kMaxPosition), f32(kMaxSpeed)};
  act_space_.shape = {1};  // :143-145
  act_space_.low = {kMinAction};
  act_space_.high = {kMaxAction};
  max_episode_steps_ = cfg.max_episode_steps;
}

void ContinuousMountainCar::do_reset(rng::Generator& np_random, std::span<float> obs) {
  // :189-190: state = [uniform(-0.6, -0.4), 0] in float64.
  pos_ = np_random.uniform(-0.6, -0.4);
  vel_ = 0.0;
  obs[0] = static_cast<float>(pos_);
  obs[1] = 0.0f;
}

StepResult ContinuousMountainCar::do_step_continuous(std::span<const float> a,
                                                     std::span<float> obs) {
  const double action = a[0];  // a float32 value
  double position = pos_, velocity = vel_;
  const double force = std::min(std::max(action, kMinAction), kMaxAction);  // :153
  // :155-166; 3 * position and force * power are float64 (exact for the float32 state).
  velocity += force * kPower - 0.0025 * std::cos(3 * position);
  if (velocity > kMaxSpeed) velocity = kMaxSpeed;
  if (velocity < -kMaxSpeed) velocity = -kMaxSpeed;
  position += velocity;
  if (position > kMaxPosition) position = kMaxPosition;
  if (position < kMinPosition) position = kMinPosition;
  if (position == kMinPosition && velocity < 0) velocity = 0;

  StepResult r;
  r.terminated = position >= kGoalPosition && velocity >= kGoalVelocity;  // :169-171
  double reward = 0;                                                      // :173-176
  if (r.terminated) reward = 100.0;
  reward -= np::pow2(action) * 0.1;  // math.pow(action[0], 2): libm pow
  r.reward = r.true_reward = reward;

  // :178: the state is kept as float32 (f32 guards the rounding against a GCC 12 bug).
  pos_ = f32(position);
  vel_ = f32(velocity);
  obs[0] = static_cast<float>(pos_);
  obs[1] = static_cast<float>(vel_);
  return r;
}

}  // namespace erts::envs::classic
