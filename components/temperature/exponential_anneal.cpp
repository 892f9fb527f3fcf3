#include "components/temperature/exponential_anneal.hpp"

#include <cmath>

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
  i.schema = schema();
  return i;
}

}  // namespace erts
