#include "components/temperature/fixed.hpp"

#include "core/config_fields.hpp"

namespace erts {

namespace {
using Config = FixedTemperature::Config;
const std::vector<Param<Config>>& params() {
  static const std::vector<Param<Config>> p = {
      param(&Config::tau, "tau", "the Boltzmann temperature; default 1.0: the paper's best fixed tau in Table 1")
          .above(0.0)};
  return p;
}
}  // namespace

Config FixedTemperature::Config::from(const ParamSet& p) { return config_of(params(), p); }

ComponentInfo FixedTemperature::info() {
  ComponentInfo i;
  i.role = "temperature";
  i.name = "fixed";
  i.doc = "constant tau (paper Tables 1-2: Fixed tau)";
  i.schema = schema_of(params());
  return i;
}

}  // namespace erts
