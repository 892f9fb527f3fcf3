// The torso family: mlp, lstm, conv, one class per file; register_torsos()
// (register_torsos.cpp) registers each of them.
#pragma once
#include "components/registry.hpp"
#include "components/torso/torso.hpp"

namespace erts {

void register_torsos(ComponentRegistry& reg);

}  // namespace erts
