#include "components/temperature/fixed.hpp"

#include "core/spec_builders.hpp"

namespace erts {

FixedTemperature::Config FixedTemperature::Config::from(const ParamSet& p) {
  return {.tau = p.get_double("tau")};
}

ComponentInfo FixedTemperature::info() {
  ComponentInfo i;
  i.role = "temperature";
  i.name = "fixed";
  i.doc = "constant tau (paper Tables 1-2: Fixed tau)";
  i.schema = {spec::real("tau", "1.0", "the Boltzmann temperature; default 1.0: Table 1's best "
                                       "fixed tau")
                  .above(0.0)};
  return i;
}

}  // namespace erts
