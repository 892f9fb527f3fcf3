// The composition rules of per-state ERTS, through the real binary (`erts explain`): the
// temperature erts_per_state needs an uncertainty role and an agent that acts per state (ppo),
// an uncertainty role needs a world model; each is a load-time error at the offending
// component (exit 2), before anything runs. The full stack loads.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "tests/common/erts_process.hpp"

namespace {

struct Case {
  const char* name;
  const char* base;      // the manifest's base mapping, indented by two
  const char* expected;  // "<line>:<col>: <message start>", or "" for a manifest that loads
};

const Case kCases[] = {
    {"per_state_without_uncertainty",
     "  env: {id: Pendulum-v1}\n  agent: {type: ppo}\n  temperature: {type: erts_per_state}\n"
     "  world_model: {type: dynamics}\n  budget: {env_steps: 100}\n",
     "5:17: temperature erts_per_state needs 'uncertainty', which no component of this "
     "configuration provides"},
    {"uncertainty_without_world_model",
     "  env: {id: Pendulum-v1}\n  agent: {type: ppo}\n  temperature: {type: erts_per_state}\n"
     "  uncertainty: {type: state_uncertainty_net}\n  budget: {env_steps: 100}\n",
     "6:17: uncertainty state_uncertainty_net needs 'world_model', which no component of this "
     "configuration provides"},
    {"per_state_with_dqn",
     "  env: {id: CartPole-v1}\n  agent: {type: dqn}\n  temperature: {type: erts_per_state}\n"
     "  replay: {type: uniform}\n  budget: {env_steps: 100}\n",
     "5:17: temperature erts_per_state needs 'uncertainty'"},
    {"per_state_with_dqn_and_models",
     "  env: {id: CartPole-v1}\n  agent: {type: dqn}\n  temperature: {type: erts_per_state}\n"
     "  world_model: {type: dynamics}\n  uncertainty: {type: state_uncertainty_net}\n"
     "  replay: {type: uniform}\n  budget: {env_steps: 100}\n",
     "5:17: temperature erts_per_state needs 'per_state', which no component of this "
     "configuration provides"},
    {"full_stack_loads",
     "  env: {id: Pendulum-v1}\n  agent: {type: ppo}\n  temperature: {type: erts_per_state}\n"
     "  world_model: {type: dynamics}\n  uncertainty: {type: state_uncertainty_net}\n"
     "  budget: {env_steps: 100}\n",
     ""},
};

TEST(ErtsPerStateRules, LoadTimeErrorsAtTheOffendingComponent) {
  const std::filesystem::path dir = erts_test::fresh_dir("erts_per_state_rules");
  std::filesystem::create_directories(dir);
  for (const Case& c : kCases) {
    const auto path = dir / (std::string(c.name) + ".yaml");
    {
      std::ofstream f(path);
      f << "study: " << c.name << "\nbase:\n"
        << c.base << "design: {type: variants, variants: {a: {}}}\nseeds: 1\n";
    }
    const auto o = erts_test::run_erts("explain " + erts_test::q(path.string()));
    if (std::string(c.expected).empty()) {
      EXPECT_EQ(o.rc, 0) << c.name << ": " << o.err;
      continue;
    }
    EXPECT_EQ(o.rc, 2) << c.name << ": " << o.err;
    EXPECT_NE(o.err.find(path.string() + ":" + c.expected), std::string::npos)
        << c.name << ": got " << o.err;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
