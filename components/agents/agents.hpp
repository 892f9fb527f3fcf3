// The agent family (dqn; grpo and ppo join it) and, until components/torso/ is built, the
// torso family.
#pragma once
#include "components/agents/agent.hpp"
#include "components/registry.hpp"

namespace erts {

void register_agents(ComponentRegistry& reg);

}  // namespace erts
