// Every component, registered explicitly (docs/architecture.md: an explicit register_all, no static
// initialisers). One line per family; each family's function lives beside its classes.
#include "components/agents/agents.hpp"
#include "components/advantage/advantage.hpp"
#include "components/entropy/entropy.hpp"
#include "components/normalize/running.hpp"
#include "components/objective/objective.hpp"
#include "components/torso/torsos.hpp"
#include "components/registry.hpp"
#include "components/replay/replays.hpp"
#include "components/temperature/temperatures.hpp"
#include "components/uncertainty/state_uncertainty_net.hpp"
#include "components/world_model/dynamics.hpp"

namespace erts {

void register_all_components(ComponentRegistry& reg) {
  register_agents(reg);        // components/agents
  register_objectives(reg);    // components/objective
  register_advantages(reg);    // components/advantage
  register_entropies(reg);     // components/entropy
  register_normalizers(reg);   // components/normalize
  register_torsos(reg);        // components/torso
  register_replays(reg);       // components/replay
  register_temperatures(reg);  // components/temperature
  register_world_models(reg);  // components/world_model
  register_uncertainties(reg); // components/uncertainty
}

}  // namespace erts
