// The `budget:` role of every trial: how long it trains and its wall-time limit. One schema,
// validated once when the manifest loads (study/manifest) and read, validated, by the runner
// and by every agent (an agent reads the count it trains for: dqn env_steps, grpo iterations).
//
//   const Budget b = parse_budget(ctx.config());
//   if (b.iterations <= 0) throw BadInput("grpo needs budget.iterations > 0");
#pragma once
#include <cstdint>

#include "core/config.hpp"
#include "core/params.hpp"

namespace erts {

struct Budget {
  std::int64_t env_steps = 0;   // env steps per trial; 0 = not counted
  std::int64_t iterations = 0;  // training iterations per trial (GRPO, PPO); 0 = not counted
  double wall_s = 0;            // per-trial wall-time limit in seconds; 0 = none
};

// env_steps, iterations, wall_s: integers/numbers >= 0, default 0.
const Schema& budget_schema();

// The validated budget of a trial config (all zeros without a `budget` role). Throws BadInput
// naming the file:line:col of a value that is not a non-negative number, or an unknown key.
Budget parse_budget(const TrialConfig& config);

}  // namespace erts
