// The per-state face of a temperature: the tau of each state an agent acts in, for an agent
// that acts per state (ppo, which provides "per_state"), learned from the rollouts that agent
// shows it (erts_per_state: a world model's chained error and an uncertainty net on it). A
// Temperature that has one returns it from Temperature::per_state(); its scalar tau() and
// signal() are then summaries for the logs.
//
// The order an agent calls it in: init() once before training with the trial's model stream
// (Stream::model); tau_at() for each state it acts in; observe_rollout() after every rollout
// with the same generator; log() adds its curves at x (env steps) after each; parameters()
// join the trial's digest.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "core/trial_log.hpp"
#include "envs/rng/generator.hpp"

namespace erts {

// What an agent that acts per state (ppo, which provides "per_state") shows its temperature
// after each rollout: the rollout's transitions, for a temperature that learns from them
// (erts_per_state trains its world model and uncertainty net). Column i = t * envs + e.
struct RolloutTransitions {
  int steps = 0, envs = 0, obs_dim = 0, act_dim = 0;
  std::span<const float> obs;       // obs_dim x steps*envs: s_t, normalised as the policy saw it
  std::span<const float> next_obs;  // obs_dim x steps*envs: s_{t+1}, normalised with the same
                                    // statistics; at an episode's end, its final observation
  std::span<const float> actions;   // act_dim x steps*envs: the action sent to the env (Box:
                                    // clipped to the bounds; Discrete(n): one-hot, act_dim = n)
  std::span<const std::uint8_t> done;  // the episode ended after step t (terminated/truncated)
  std::span<const float> abs_advantage;  // |A| per sample (the agent's own, before
                                         // normalisation): for a prioritised model, if wanted
};

class PerStateTemperature {
 public:
  virtual ~PerStateTemperature() = default;
  // The tau for one (normalised) observation.
  virtual double tau_at(std::span<const float> obs) = 0;
  virtual void init(rng::Generator& model_rng) = 0;
  virtual void observe_rollout(const RolloutTransitions& r, rng::Generator& model_rng) = 0;
  virtual void log(TrialLog& log, double x) const = 0;
  virtual std::vector<double> parameters() const = 0;
};

}  // namespace erts
