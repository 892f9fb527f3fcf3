// Every component, registered explicitly (STYLE.md: an explicit register_all, no static
// initialisers). One line per family; each family's function lives beside its classes.
#include "components/registry.hpp"

namespace erts {

void register_all_components(ComponentRegistry& /*reg*/) {
  // Families add their registration calls here, e.g. register_temperatures(reg);
}

}  // namespace erts
