// The replay family: uniform, prioritized.
#pragma once
#include "components/registry.hpp"
#include "components/replay/replay.hpp"

namespace erts {

void register_replays(ComponentRegistry& reg);

}  // namespace erts
