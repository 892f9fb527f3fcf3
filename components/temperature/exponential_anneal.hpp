// `exponential_anneal`: tau decays geometrically from tau_start to tau_end with the schedule
// progress p the agent sets (the same clock as linear_anneal: dqn's
// (t - learning_starts) / budget, grpo's iteration / iterations, ppo's share of the budget):
//     tau = tau_start * (tau_end / tau_start)^p,   p clamped to [0, 1],
// the multiplicative counterpart of linear_anneal (a constant ratio per unit of progress, as
// the epsilon and temperature decays of many DQN implementations: eps *= decay each step).
// Beside linear_anneal it spends less of the budget at high tau: at p = 0.5 it is the
// geometric mean of the ends (0.447 for 2.0 -> 0.1) where linear_anneal is at their
// arithmetic mean (1.05). The ends are exact: tau_start at p = 0 and tau_end at p = 1.
#pragma once
#include "components/temperature/anneal.hpp"

namespace erts {

class ExponentialAnnealTemperature final : public AnnealTemperature {
 public:
  static ComponentInfo info();
  using AnnealTemperature::AnnealTemperature;

 private:
  double at(double p) const override;
};

}  // namespace erts
