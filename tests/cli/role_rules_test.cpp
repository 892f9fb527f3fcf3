// The role rules, through the real binary and registries (`erts explain`): a role the agent
// does not use, a component type the agent cannot take, an env whose action space the agent
// cannot act in, ppo's lstm minibatch rule, and a shaping discount that is not the discount the
// returns use (under every agent) are load-time errors at the offending key (exit 2), before
// anything runs.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "tests/common/erts_process.hpp"

namespace {

struct Case {
  const char* name;
  const char* base;      // the manifest's base mapping, indented by two
  const char* expected;  // "<line>:<col>: <message start>"
};

const Case kCases[] = {
    {"grpo_with_replay",
     "  env: {id: CartPole-v1}\n  agent: {type: grpo}\n  temperature: {type: fixed}\n"
     "  replay: {type: uniform}\n  budget: {iterations: 2}\n",
     "6:12: role 'replay' is not used by agent grpo, so it would change nothing"},
    {"dqn_with_lstm",
     "  env: {id: CartPole-v1}\n  agent: {type: dqn}\n  temperature: {type: fixed}\n"
     "  replay: {type: uniform}\n  torso: {type: lstm}\n  budget: {env_steps: 100}\n",
     "7:11: agent dqn cannot take torso lstm (it takes a torso that provides feedforward; lstm "
     "provides recurrent: erts list components)"},
    {"dqn_without_replay",
     "  env: {id: CartPole-v1}\n  agent: {type: dqn}\n  temperature: {type: fixed}\n"
     "  torso: {type: mlp}\n  budget: {env_steps: 100}\n",
     "4:11: agent dqn needs a 'replay' role"},
    {"ppo_with_uniform_replay",
     "  env: {id: CartPole-v1}\n  agent: {type: ppo}\n  replay: {type: uniform}\n"
     "  budget: {env_steps: 100}\n",
     "5:12: agent ppo cannot take replay uniform (it takes replay: none, prioritized)"},
    {"ppo_lstm_minibatches",
     "  env: {id: CartPole-v1}\n  agent: {type: ppo, num_envs: 3, num_minibatches: 2}\n"
     "  torso: {type: lstm}\n  budget: {env_steps: 100}\n",
     "4:35: agent ppo with torso lstm: num_envs (3) must be a multiple of num_minibatches (2)"},
    // The shaping discount against the discount the returns use, under every agent: ppo's is
    // its advantage's (here the role default's), grpo's returns are undiscounted.
    {"ppo_shaping_gamma",
     "  env: {id: MountainCar-v0, reward_shaping: true, shaping_gamma: 0.5}\n"
     "  agent: {type: ppo}\n  budget: {env_steps: 100}\n",
     "3:51: env MountainCar-v0.shaping_gamma (0.5) must equal advantage gae.gamma (0.99, default "
     "of agent ppo (CleanRL ppo.py)), the discount of this trial's returns"},
    {"ppo_shaping_gamma_advantage",
     "  env: {id: MountainCar-v0, reward_shaping: true, shaping_gamma: 0.5}\n"
     "  agent: {type: ppo}\n  advantage: {type: monte_carlo, gamma: 0.9}\n"
     "  budget: {env_steps: 100}\n",
     "3:51: env MountainCar-v0.shaping_gamma (0.5) must equal advantage monte_carlo.gamma (0.9, "},
    {"grpo_shaping_gamma",
     "  env: {id: MountainCar-v0, reward_shaping: true}\n  agent: {type: grpo}\n"
     "  temperature: {type: fixed}\n  budget: {iterations: 2}\n",
     "3:9: env MountainCar-v0.shaping_gamma (0.99) must equal agent grpo's discount (1: its "
     "returns are undiscounted)"},
    {"grpo_with_lstm",
     "  env: {id: CartPole-v1}\n  agent: {type: grpo}\n  temperature: {type: fixed}\n"
     "  torso: {type: lstm}\n  budget: {iterations: 2}\n",
     "6:11: agent grpo cannot take torso lstm (it takes a torso that provides feedforward; lstm "
     "provides recurrent: erts list components)"},
    // An env whose actions the agent cannot take, at the env's id (what the env's registration
    // declares, per its parameters: CarRacing-v3's kind follows `continuous`).
    {"dqn_on_a_box_env",
     "  env: {id: Pendulum-v1}\n  agent: {type: dqn}\n  temperature: {type: fixed}\n"
     "  replay: {type: uniform}\n  torso: {type: mlp}\n  budget: {env_steps: 100}\n",
     "3:9: agent dqn cannot take env Pendulum-v1 (it takes an env that provides "
     "discrete_actions; Pendulum-v1 provides continuous_actions: erts list envs)"},
    {"grpo_on_a_box_env",
     "  env: {id: LunarLanderContinuous-v3}\n  agent: {type: grpo}\n  budget: {iterations: 2}\n",
     "3:9: agent grpo cannot take env LunarLanderContinuous-v3 (it takes an env that provides "
     "discrete_actions; LunarLanderContinuous-v3 provides continuous_actions: erts list envs)"},
    {"reinforce_on_a_box_env",
     "  env: {id: CarRacing-v3, continuous: true}\n  agent: {type: reinforce}\n"
     "  budget: {env_steps: 100}\n",
     "3:9: agent reinforce cannot take env CarRacing-v3 (it takes an env that provides "
     "discrete_actions; CarRacing-v3 provides continuous_actions: erts list envs)"},
};

TEST(RoleRules, LoadTimeErrorsAtTheOffendingKey) {
  const std::filesystem::path dir = erts_test::fresh_dir("role_rules");
  std::filesystem::create_directories(dir);
  for (const Case& c : kCases) {
    const auto path = dir / (std::string(c.name) + ".yaml");
    {
      std::ofstream f(path);
      f << "study: " << c.name << "\nbase:\n"
        << c.base << "design: {type: variants, variants: {a: {}}}\nseeds: 1\n";
    }
    const auto o = erts_test::run_erts("explain " + erts_test::q(path.string()));
    EXPECT_EQ(o.rc, 2) << c.name << ": " << o.err;
    EXPECT_NE(o.err.find(path.string() + ":" + c.expected), std::string::npos)
        << c.name << ": got " << o.err;
  }
  std::filesystem::remove_all(dir);
}

// The same agents on envs whose actions they take load: a discrete CarRacing-v3 under
// reinforce, ppo on both kinds.
TEST(RoleRules, AnAgentOnAnEnvWhoseActionsItTakesLoads) {
  const std::filesystem::path dir = erts_test::fresh_dir("role_rules_ok");
  std::filesystem::create_directories(dir);
  const char* bases[] = {
      "  env: {id: CarRacing-v3, continuous: false}\n  agent: {type: reinforce}\n"
      "  torso: {type: conv}\n  budget: {env_steps: 100}\n",
      "  env: {id: Pendulum-v1}\n  agent: {type: ppo}\n  budget: {env_steps: 100}\n",
      "  env: {id: CartPole-v1}\n  agent: {type: ppo}\n  budget: {env_steps: 100}\n"};
  int k = 0;
  for (const char* base : bases) {
    const auto path = dir / ("ok" + std::to_string(k++) + ".yaml");
    {
      std::ofstream f(path);
      f << "study: ok\nbase:\n" << base << "design: {type: variants, variants: {a: {}}}\nseeds: 1\n";
    }
    const auto o = erts_test::run_erts("explain " + erts_test::q(path.string()));
    EXPECT_EQ(o.rc, 0) << base << ": " << o.err;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
