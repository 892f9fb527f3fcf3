// A trial's resolved configuration: for each role of the manifest's `base` (env, agent, torso,
// replay, temperature, budget, ...), the component type and its raw parameters with the place
// each came from. The manifest loader builds it (base + includes + variant overrides + --set);
// the component registry validates it before any training starts; the runner builds from it.
#pragma once
#include <map>
#include <string>

#include "core/params.hpp"

namespace erts {

struct ComponentConfig {
  std::string type;    // component name ("dqn", "erts"); for role env: the Gymnasium id
  std::string where;   // where `type` was set (file:line:col)
  RawParams params;    // every key but `type`
};

// role -> component. Roles without a `type` (budget) have type "".
using TrialConfig = std::map<std::string, ComponentConfig>;

}  // namespace erts
