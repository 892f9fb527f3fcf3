// The temperature slot: the tau of a Boltzmann policy softmax(x / tau).
//
// A temperature reads a schedule clock (progress through the budget) and/or an error signal d
// the agent feeds it (DQN: the training batch's mean |TD error| per update; GRPO: the group's
// reward std or mean |advantage| per iteration). Which signal it needs is declared in its
// registry entry (ComponentInfo::needs), so that a temperature whose signal the agent does not
// produce is rejected before training starts.
#pragma once
#include <cmath>
#include <limits>
#include <span>

namespace erts {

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
  // One observation of the error signal (one update, or one group).
  virtual void observe(double /*d*/) {}
  // The tau for one (normalised) observation, as an agent that acts per state asks for it
  // (ppo). A scalar temperature answers every state with tau(); a per-state one
  // (erts_per_state) overrides both.
  virtual bool per_state() const { return false; }
  virtual double tau_at(std::span<const float> /*obs*/) { return tau(); }
};

}  // namespace erts
