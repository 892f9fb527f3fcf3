// The temperature family: fixed, linear_anneal, vdbe_softmax, erts (+ aliases erts_variance,
// erts_advantage). One class per file, named by its manifest name.
#pragma once
#include "components/registry.hpp"
#include "components/temperature/temperature.hpp"

namespace erts {

void register_temperatures(ComponentRegistry& reg);

}  // namespace erts
