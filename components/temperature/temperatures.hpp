// The temperature family: one class per file, named by its manifest name; register_temperatures()
// (register_temperatures.cpp) registers each of them.
#pragma once
#include "components/registry.hpp"
#include "components/temperature/temperature.hpp"

namespace erts {

void register_temperatures(ComponentRegistry& reg);

}  // namespace erts
