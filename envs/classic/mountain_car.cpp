#include "envs/classic/mountain_car.hpp"

#include <algorithm>
#include <cmath>

#include "envs/classic/common.hpp"

namespace erts::envs::classic {
namespace {
// mountain_car.py:109-116
constexpr double kMinPosition = -1.2;
constexpr double kMaxPosition = 0.6;
constexpr double kMaxSpeed = 0.07;
constexpr double kGoalPosition = 0.5;
constexpr double kGoalVelocity = 0.0;
constexpr double kForce = 0.001;
constexpr double kGravity = 0.0025;
}  // namespace

Schema MountainCarConfig::schema() {
  Schema s{max_episode_steps_spec(200)};
  ParamSpec on;
  on.name = "reward_shaping";
  on.type = ParamType::Bool;
  on.def = "false";
  on.doc = "potential-based shaping r + gamma*Phi(s') - Phi(s), Phi = scale*(0.5 v^2 + "
           "0.0025 sin(3x)/3), Phi = 0 at termination; off = Gymnasium's reward";
  s.push_back(on);
  ParamSpec scale;
  scale.name = "shaping_scale";
  scale.type = ParamType::Double;
  scale.def = "100";
  scale.lo = 0.0;
  scale.doc = "scale of the potential Phi (energy per unit mass in Gymnasium's units)";
  s.push_back(scale);
  ParamSpec gamma;
  gamma.name = "shaping_gamma";
  gamma.type = ParamType::Double;
  gamma.def = "0.99";
  gamma.lo = 0.0;
  gamma.hi = 1.0;
  gamma.doc = "discount in the shaping term; must equal the discount of the trial's returns (dqn: agent.gamma; ppo: the advantage's gamma; grpo: 1)";
  s.push_back(gamma);
  return s;
}

MountainCarConfig MountainCarConfig::from(const ParamSet& p) {
  MountainCarConfig c;
  c.max_episode_steps = static_cast<int>(p.get_int("max_episode_steps"));
  c.reward_shaping = p.get_bool("reward_shaping");
  c.shaping_scale = p.get_double("shaping_scale");
  c.shaping_gamma = p.get_double("shaping_gamma");
  return c;
}

MountainCar::MountainCar(const MountainCarConfig& cfg) : cfg_(cfg) {
  id_ = "MountainCar-v0";
  obs_space_.shape = {2};  // mountain_car.py:118-119, float32 bounds
  obs_space_.low = {f32(kMinPosition), f32(-kMaxSpeed)};
  obs_space_.high = {f32(kMaxPosition), f32(kMaxSpeed)};
  act_space_.discrete = true;
  act_space_.n = 3;
  max_episode_steps_ = cfg.max_episode_steps;
}

double MountainCar::potential(double position, double velocity) const {
  if (!cfg_.reward_shaping) return 0.0;
  return cfg_.shaping_scale * (0.5 * velocity * velocity + kGravity * std::sin(3 * position) / 3);
}

void MountainCar::do_reset(rng::Generator& np_random, std::span<float> obs) {
  // mountain_car.py:165-166: state = [uniform(-0.6, -0.4), 0] in float64.
  pos_ = np_random.uniform(-0.6, -0.4);
  vel_ = 0.0;
  obs[0] = static_cast<float>(pos_);
  obs[1] = 0.0f;
}

StepResult MountainCar::do_step_discrete(int a, std::span<float> obs) {
  const double phi_before = potential(pos_, vel_);
  double position = pos_, velocity = vel_;
  // mountain_car.py:138-143, float64 (np.clip is min(max(v, lo), hi) for finite values).
  velocity += (a - 1) * kForce + std::cos(3 * position) * (-kGravity);
  velocity = std::min(std::max(velocity, -kMaxSpeed), kMaxSpeed);
  position += velocity;
  position = std::min(std::max(position, kMinPosition), kMaxPosition);
  if (position == kMinPosition && velocity < 0) velocity = 0;
  pos_ = position, vel_ = velocity;
  obs[0] = static_cast<float>(position);
  obs[1] = static_cast<float>(velocity);

  StepResult r;
  r.terminated = position >= kGoalPosition && velocity >= kGoalVelocity;  // :145-147
  r.true_reward = -1.0;                                                   // :148
  r.reward = r.true_reward;
  if (cfg_.reward_shaping) {
    const double phi_after = r.terminated ? 0.0 : potential(position, velocity);
    r.reward = r.true_reward + cfg_.shaping_gamma * phi_after - phi_before;
  }
  return r;
}

}  // namespace erts::envs::classic
