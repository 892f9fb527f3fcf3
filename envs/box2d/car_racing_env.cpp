#include "envs/box2d/car_racing_env.hpp"

#include <algorithm>
#include <array>

#include "envs/box2d/car_racing_render.hpp"
#include <stdexcept>

namespace erts::envs::box2d {

namespace {
StepResult to_result(const CarRacingPhysics::Outcome& o) {
  StepResult r;
  r.reward = r.true_reward = o.reward;
  r.terminated = o.terminated;
  return r;
}
}  // namespace

CarRacingEnv::CarRacingEnv(const CarRacingConfig& cfg, int max_episode_steps) : physics_(cfg) {
  id_ = "CarRacing-v3";
  using namespace car_racing;
  obs_space_.shape = {kStateH, kStateW, 3};
  obs_space_.low.assign(kStateH * kStateW * 3, 0.0);
  obs_space_.high.assign(kStateH * kStateW * 3, 255.0);
  if (cfg.continuous) {
    act_space_.shape = {3};  // steer, gas, brake
    act_space_.low = {-1.0, 0.0, 0.0};
    act_space_.high = {1.0, 1.0, 1.0};
  } else {
    act_space_.discrete = true;
    act_space_.n = 5;  // nothing, right, left, gas, brake
  }
  max_episode_steps_ = max_episode_steps;
}

// self.state = self._render("state_pixels") (car_racing_render.hpp), uint8 values as floats.
void CarRacingEnv::observe(std::span<float> obs) const {
  std::array<std::uint8_t, 96 * 96 * 3> frame;
  if (physics_.config().fast_render) render_car_racing_state_fast(physics_, frame);
  else render_car_racing_state(physics_, frame);
  std::copy(frame.begin(), frame.end(), obs.begin());
}

void CarRacingEnv::do_reset(rng::Generator& np_random, std::span<float> obs) {
  physics_.reset(np_random);
  observe(obs);
}

StepResult CarRacingEnv::do_step_discrete(int a, std::span<float> obs) {
  if (physics_.config().continuous) throw std::logic_error(id_ + " (continuous=true) has a continuous action space");
  const auto r = to_result(physics_.step_discrete(a));
  observe(obs);
  return r;
}

StepResult CarRacingEnv::do_step_continuous(std::span<const float> a, std::span<float> obs) {
  if (!physics_.config().continuous) throw std::logic_error(id_ + " (continuous=false) has a discrete action space");
  if (a.size() != 3) throw std::invalid_argument(id_ + ": action must have 3 components");
  // action.astype(np.float64): the float32 values promoted.
  const std::array<double, 3> action{a[0], a[1], a[2]};
  const auto r = to_result(physics_.step_continuous(action));
  observe(obs);
  return r;
}

}  // namespace erts::envs::box2d
