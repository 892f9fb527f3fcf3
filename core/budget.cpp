#include "core/budget.hpp"

#include "core/spec_builders.hpp"

namespace erts {

const Schema& budget_schema() {
  static const Schema s = {
      spec::integer("env_steps", "0",
                    "env steps per trial (0: not counted; agents that count iterations use those)")
          .at_least(0.0),
      spec::integer("iterations", "0", "training iterations per trial (GRPO, PPO; 0: not counted)")
          .at_least(0.0),
      spec::real("wall_s", "0",
                 "wall-time limit per trial in seconds; the trial fails past it (0: none)")
          .at_least(0.0),
  };
  return s;
}

Budget parse_budget(const TrialConfig& config) {
  Budget b;
  auto it = config.find("budget");
  if (it == config.end()) return b;
  const ParamSet p = ParamSet::parse(budget_schema(), it->second.params, "budget", it->second.where);
  b.env_steps = p.get_int("env_steps");
  b.iterations = p.get_int("iterations");
  b.wall_s = p.get_double("wall_s");
  return b;
}

}  // namespace erts
