// `linear_anneal`: tau moves linearly from tau_start to tau_end with the schedule progress the
// agent sets (paper Tables 1-2, "Anneal 2.0 -> 0.1" and "Anneal 3.0 -> 0.2").
//
// Progress (decided here, tested in tests/components/temperature_test.cpp): the paper's final
// taus (0.195 for 2.0 -> 0.1 over 10,000 steps, 0.293 for 3.0 -> 0.2 over 15,000) are both
// what a linear schedule over the whole budget gives at progress (budget - 500) / budget.
// We read that as the schedule being counted from learning_starts (500) while its length is
// the full budget: the agent (dqn) sets
//     progress = clamp((t - learning_starts) / budget, 0, 1),   t = env steps so far,
// i.e. the schedule clock is the number of training steps, and it never reaches tau_end
// inside the budget. This is the most common way such a schedule is written (a counter of
// updates over the total step budget) and, unlike "read at the last evaluation point",
// it makes the logged final tau at t = budget equal the paper's number.
#pragma once
#include "components/temperature/anneal.hpp"

namespace erts {

class LinearAnnealTemperature final : public AnnealTemperature {
 public:
  static ComponentInfo info();
  using AnnealTemperature::AnnealTemperature;

 private:
  // This form is exact at both ends (tau_end at p = 1, not tau_end + rounding).
  double at(double p) const override { return (1.0 - p) * c_.tau_start + p * c_.tau_end; }
};

}  // namespace erts
