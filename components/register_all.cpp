// Every component, registered explicitly (docs/architecture.md: an explicit register_all, no static
// initialisers). One line per family; each family's function lives beside its classes.
#include "components/agents/agents.hpp"
#include "components/agents/grpo.hpp"
#include "components/torso/mlp_torso.hpp"
#include "components/registry.hpp"
#include "components/replay/replays.hpp"
#include "components/temperature/temperatures.hpp"

namespace erts {

void register_all_components(ComponentRegistry& reg) {
  register_agents(reg);        // components/agents
  register_grpo(reg);          // components/agents/grpo
  register_torsos(reg);        // components/torso/mlp_torso
  register_replays(reg);       // components/replay
  register_temperatures(reg);  // components/temperature
}

}  // namespace erts
