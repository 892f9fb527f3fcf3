// The temperature slot: the tau of a Boltzmann policy softmax(x / tau).
//
// A temperature reads a schedule clock (progress through the budget) and/or an error signal d
// from the Signals the agent measures (DQN: the training batch's mean |TD error| per update;
// GRPO: the group's reward std or mean |advantage| per iteration; signals.hpp). Which signal it
// needs is declared in its registry entry (ComponentInfo::needs), so that a temperature whose
// signal the agent does not produce is rejected before training starts.
#pragma once
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "components/temperature/signals.hpp"
#include "core/trial_log.hpp"
#include "envs/rng/generator.hpp"
#include "components/role_of.hpp"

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

class Temperature {
 public:
  virtual ~Temperature() = default;
  // Current tau.
  virtual double tau() const = 0;
  // Current signal d that drives tau (NaN for schedules that use none).
  virtual double signal() const { return std::numeric_limits<double>::quiet_NaN(); }
  // Progress through the schedule, in [0, 1] (the agent defines it: DQN steps since
  // learning_starts over the budget, GRPO iteration i / N).
  virtual void set_progress(double /*progress*/) {}
  // The scalar signal this temperature is driven by (erts: its `signal`; vdbe_softmax:
  // td_error), or none (a schedule, a per-state temperature).
  virtual std::optional<Signal> driven_by() const { return std::nullopt; }
  // What an agent calls after each update (or group) with the signals it measured: the
  // temperature observes the one it is driven by and ignores the rest.
  void observe(const Signals& s) {
    if (const auto k = driven_by()) observe(s[*k]);
  }
  // One observation of the error signal d it is driven by.
  virtual void observe(double /*d*/) {}
  // The tau for one (normalised) observation, as an agent that acts per state asks for it
  // (ppo). A scalar temperature answers every state with tau(); a per-state one
  // (erts_per_state) overrides both.
  virtual bool per_state() const { return false; }
  virtual double tau_at(std::span<const float> /*obs*/) { return tau(); }
  // A learning temperature: init() once before training with the trial's model stream
  // (Stream::model), then observe_rollout() after every rollout with the same generator;
  // log() adds its curves at x (env steps) after each; parameters() joins the digest.
  virtual void init(rng::Generator& /*model_rng*/) {}
  virtual void observe_rollout(const RolloutTransitions& /*r*/, rng::Generator& /*model_rng*/) {}
  virtual void log(TrialLog& /*log*/, double /*x*/) const {}
  virtual std::vector<double> parameters() const { return {}; }
  // Checkpoints: a temperature that can be saved and restored exactly says so and gives its
  // whole state as numbers. One that does not (the default) makes an agent skip checkpoints,
  // rather than resume into a different run.
  virtual bool checkpointable() const { return false; }
  virtual std::vector<double> state() const { return {}; }
  virtual void set_state(std::span<const double> /*s*/) {}
};

template <>
struct RoleOf<Temperature> {
  static constexpr std::string_view name = "temperature";
};

}  // namespace erts
