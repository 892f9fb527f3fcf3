#include "envs/box2d/bipedal_walker_env.hpp"

#include <array>
#include <numbers>
#include <stdexcept>
#include <string>
#include <typeinfo>
#include <vector>

namespace erts::envs::box2d {

namespace {
// observation_space (lines 201-243): bounds as float32 values.
Space walker_observation_space() {
  const double pi = static_cast<float>(std::numbers::pi);
  Space s;
  s.shape = {BipedalWalkerPhysics::kObsDim};
  s.low = {-pi, -5, -5, -5, -pi, -5, -pi, -5, -0.0, -pi, -5, -pi, -5, -0.0};
  s.high = {pi, 5, 5, 5, pi, 5, pi, 5, 5, pi, 5, pi, 5, 5};
  for (int i = 0; i < 10; ++i) {
    s.low.push_back(-1);
    s.high.push_back(1);
  }
  return s;
}
}  // namespace

BipedalWalkerEnv::BipedalWalkerEnv(bool hardcore, int max_episode_steps) : physics_(hardcore) {
  id_ = hardcore ? "BipedalWalkerHardcore-v3" : "BipedalWalker-v3";
  obs_space_ = walker_observation_space();
  act_space_.shape = {BipedalWalkerPhysics::kActDim};
  act_space_.low.assign(BipedalWalkerPhysics::kActDim, -1.0);
  act_space_.high.assign(BipedalWalkerPhysics::kActDim, 1.0);
  max_episode_steps_ = max_episode_steps;
}

void BipedalWalkerEnv::do_reset(rng::Generator& np_random, std::span<float> obs) {
  physics_.reset(np_random, obs.first<BipedalWalkerPhysics::kObsDim>());
}

namespace {
// The float32 action as Gymnasium uses it (float32 values promoted to float64).
std::array<double, 4> walker_action(const std::string& id, std::span<const float> a) {
  if (a.size() != BipedalWalkerPhysics::kActDim)
    throw std::invalid_argument(id + ": action must have 4 components");
  return {a[0], a[1], a[2], a[3]};
}
StepResult result_of(const BipedalWalkerPhysics::Outcome& out) {
  StepResult r;
  r.reward = r.true_reward = out.reward;
  r.terminated = out.terminated;
  return r;
}
}  // namespace

StepResult BipedalWalkerEnv::do_step_continuous(std::span<const float> a, std::span<float> obs) {
  const std::array<double, 4> action = walker_action(id_, a);
  return result_of(physics_.step(action, obs.first<BipedalWalkerPhysics::kObsDim>()));
}

bool BipedalWalkerEnv::do_step_continuous_together(std::span<Env* const> envs,
                                                   std::span<const std::span<const float>> actions,
                                                   std::span<const std::span<float>> obs,
                                                   std::span<StepResult> out) {
  const std::size_t n = envs.size();
  // The thread's scratch, kept between calls: a step allocates nothing once warm.
  thread_local std::vector<BipedalWalkerPhysics*> walkers;
  thread_local std::vector<std::array<double, 4>> a;
  thread_local std::vector<std::span<const double, 4>> as;
  thread_local std::vector<std::span<float, BipedalWalkerPhysics::kObsDim>> os;
  thread_local std::vector<BipedalWalkerPhysics::Outcome> o;
  walkers.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    auto* w = typeid(*envs[k]) == typeid(BipedalWalkerEnv) ? static_cast<BipedalWalkerEnv*>(envs[k]) : nullptr;
    if (w == nullptr) return false;
    walkers[k] = &w->physics_;
  }
  a.resize(n);
  as.clear();
  os.clear();
  for (std::size_t k = 0; k < n; ++k) {
    a[k] = walker_action(envs[k]->id(), actions[k]);
    as.emplace_back(a[k]);
    os.emplace_back(obs[k].first<BipedalWalkerPhysics::kObsDim>());
  }
  o.resize(n);
  BipedalWalkerPhysics::step_together(walkers, as, os, o);
  for (std::size_t k = 0; k < n; ++k) out[k] = result_of(o[k]);
  return true;
}

}  // namespace erts::envs::box2d
