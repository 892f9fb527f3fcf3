// Every component, registered explicitly (STYLE.md: an explicit register_all, no static
// initialisers). One line per family; each family's function lives beside its classes.
#include "components/registry.hpp"
#include "components/replay/replays.hpp"
#include "components/temperature/temperatures.hpp"

namespace erts {

void register_all_components(ComponentRegistry& reg) {
  register_temperatures(reg);  // components/temperature
  register_replays(reg);       // components/replay
}

}  // namespace erts
