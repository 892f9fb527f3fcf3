#include "components/temperature/linear_anneal.hpp"

#include "core/spec_builders.hpp"

namespace erts {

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
