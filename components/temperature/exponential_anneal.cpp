#include "components/temperature/exponential_anneal.hpp"

#include <cmath>

#include "core/spec_builders.hpp"

namespace erts {

double ExponentialAnnealTemperature::at(double p) const {
  return p >= 1.0 ? c_.tau_end : c_.tau_start * std::pow(c_.tau_end / c_.tau_start, p);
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
