// The agent family's registrations (called from components/register_all.cpp).
#include <memory>

#include "components/agents/agents.hpp"
#include "components/agents/dqn.hpp"
#include "components/agents/grpo.hpp"
#include "components/agents/ppo.hpp"
#include "components/agents/reinforce.hpp"

namespace erts {

void register_agents(ComponentRegistry& reg) {
  reg.add<Agent>(DqnAgent::info(), [](const ParamSet& p, const BuildContext&) {
    return std::make_unique<DqnAgent>(DqnAgent::Config::from(p));
  });
  register_grpo(reg);  // components/agents/grpo.cpp
  register_ppo(reg);   // components/agents/ppo.cpp
  register_reinforce(reg);  // components/agents/reinforce.cpp
}

}  // namespace erts
