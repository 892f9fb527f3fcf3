#include "components/temperature/anneal.hpp"

#include "core/config_fields.hpp"

namespace erts {

namespace {
using Config = AnnealTemperature::Config;
const std::vector<Param<Config>>& params() {
  static const std::vector<Param<Config>> p = {
      param(&Config::tau_start, "tau_start",
            "tau at progress 0; default: paper Table 1's anneal "
            "start")
          .above(0.0),
      param(&Config::tau_end, "tau_end", "tau at progress 1; default: paper Table 1's anneal end")
          .above(0.0)};
  return p;
}
}  // namespace

Config AnnealTemperature::Config::from(const ParamSet& p) { return config_of(params(), p); }

Schema AnnealTemperature::schema() { return schema_of(params()); }

}  // namespace erts
