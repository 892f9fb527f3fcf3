#include "components/temperature/exponential_anneal.hpp"

#include <algorithm>
#include <cmath>

#include "core/spec_builders.hpp"

namespace erts {

ExponentialAnnealTemperature::Config ExponentialAnnealTemperature::Config::from(const ParamSet& p) {
  return {.tau_start = p.get_double("tau_start"), .tau_end = p.get_double("tau_end")};
}

void ExponentialAnnealTemperature::set_progress(double progress) {
  const double p = std::clamp(progress, 0.0, 1.0);
  tau_ = p >= 1.0 ? c_.tau_end : c_.tau_start * std::pow(c_.tau_end / c_.tau_start, p);
}

ComponentInfo ExponentialAnnealTemperature::info() {
  ComponentInfo i;
  i.role = "temperature";
  i.name = "exponential_anneal";
  i.doc = "tau geometric from tau_start to tau_end in the agent's schedule progress p: "
          "tau_start (tau_end / tau_start)^p";
  i.schema = {
      spec::real("tau_start", "2.0", "tau at progress 0; default: paper Table 1's anneal start")
          .above(0.0),
      spec::real("tau_end", "0.1", "tau at progress 1; default: paper Table 1's anneal end")
          .above(0.0)};
  return i;
}

}  // namespace erts
