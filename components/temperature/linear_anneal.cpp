#include "components/temperature/linear_anneal.hpp"

namespace erts {

ComponentInfo LinearAnnealTemperature::info() {
  ComponentInfo i;
  i.role = "temperature";
  i.name = "linear_anneal";
  i.doc = "tau linear from tau_start to tau_end in the agent's schedule progress "
          "(dqn: (t - learning_starts) / budget)";
  i.schema = schema();
  return i;
}

}  // namespace erts
