// The error signals an agent measures, as one typed value: an agent fills in what it measures
// (dqn: each update's mean |TD error| and its ratio to the mean |TD target|; grpo: each
// group's reward std and mean |advantage|; ppo: each rollout's mean |TD error| and mean
// |advantage|; reinforce: each batch's mean |G_t - mean G| of its returns-to-go) and hands
// the whole value to its temperature, which reads the one it is driven by
// (Temperature::driven_by). An agent never asks which signal its temperature wants; a new
// signal is one field here, one name in signal_names(), the agents that measure it and the
// `provides` of their registrations.
#pragma once
#include <array>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>

namespace erts {

enum class Signal { td_error, reward_std, mean_abs_advantage, relative_td_error };

// The manifest names, in Signal's order (a temperature's `signal` parameter, the names an
// agent `provides` and a temperature `needs`).
inline constexpr std::array<std::string_view, 4> kSignalNames = {
    "td_error", "reward_std", "mean_abs_advantage", "relative_td_error"};

inline std::string_view signal_name(Signal s) { return kSignalNames[static_cast<std::size_t>(s)]; }

// The Signal of a manifest name; std::invalid_argument for another (a schema's choice() has
// refused it before any component is built).
inline Signal parse_signal(std::string_view name) {
  for (std::size_t i = 0; i < kSignalNames.size(); ++i)
    if (kSignalNames[i] == name) return static_cast<Signal>(i);
  throw std::invalid_argument("unknown signal '" + std::string(name) + "'");
}

struct Signals {
  static constexpr double none = std::numeric_limits<double>::quiet_NaN();
  double td_error = none;            // mean raw |TD error| (dqn: the training batch's, before
                                     // the optimiser step; ppo: the rollout's mean |delta|)
  double reward_std = none;          // grpo: the group's reward std
  double mean_abs_advantage = none;  // mean |advantage| before normalisation (reinforce: of
                                     // the returns-to-go about their mean)
  // mean |TD error| / (mean |TD target| + 1e-8) (dqn: the training batch's): the TD error in
  // units of the values it is an error of, so one kappa can serve envs whose returns differ in
  // scale (CartPole's targets near 100, MountainCar's near -100, a sparse task's near 0)
  double relative_td_error = none;

  double operator[](Signal s) const {
    switch (s) {
      case Signal::td_error: return td_error;
      case Signal::reward_std: return reward_std;
      case Signal::mean_abs_advantage: return mean_abs_advantage;
      case Signal::relative_td_error: return relative_td_error;
    }
    return none;
  }
};

}  // namespace erts
