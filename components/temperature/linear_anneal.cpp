#include "components/temperature/linear_anneal.hpp"

#include <algorithm>

#include "core/spec_builders.hpp"

namespace erts {

LinearAnnealTemperature::Config LinearAnnealTemperature::Config::from(const ParamSet& p) {
  return {.tau_start = p.get_double("tau_start"), .tau_end = p.get_double("tau_end")};
}

void LinearAnnealTemperature::set_progress(double progress) {
  const double p = std::clamp(progress, 0.0, 1.0);
  // this form is exact at both ends (tau_end at p = 1, not tau_end + rounding)
  tau_ = (1.0 - p) * c_.tau_start + p * c_.tau_end;
}

ComponentInfo LinearAnnealTemperature::info() {
  ComponentInfo i;
  i.role = "temperature";
  i.name = "linear_anneal";
  i.doc = "tau linear from tau_start to tau_end in the agent's schedule progress "
          "(dqn: (t - learning_starts) / budget)";
  i.schema = {spec::real("tau_start", "2.0", "tau at progress 0; default: paper Table 1").above(0.0),
              spec::real("tau_end", "0.1", "tau at progress 1; default: paper Table 1").above(0.0)};
  return i;
}

}  // namespace erts
