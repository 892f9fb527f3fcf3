// The temperature slot: the tau of a Boltzmann policy softmax(x / tau).
//
// A temperature reads a schedule clock (progress through the budget) and/or an error signal d
// from the Signals the agent measures (DQN: the training batch's mean |TD error| per update;
// GRPO: the group's reward std or mean |advantage| per iteration; each agent's, signals.hpp). Which signal it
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
#include "components/role_of.hpp"

namespace erts {

class PerStateTemperature;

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
  // A per-state temperature (erts_per_state) answers with its per-state face
  // (per_state.hpp), which an agent that acts per state (ppo) asks for the tau of each state
  // and shows its rollouts; a scalar temperature has none, and such an agent uses tau().
  virtual PerStateTemperature* per_state() { return nullptr; }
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
