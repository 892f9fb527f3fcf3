// Steps per second of the Box2D envs on one core: random actions, auto-reset (reset time
// included), as Gymnasium's throughput.json measures them. Counters: `box2d_step_frac` is the
// share of wall time spent inside b2World::Step (Box2D's own b2Profile timer, summed over
// steps and the resets' steps); the rest is erts's code (action handling, lidar ray casts,
// observation, reward, world construction in reset). Gymnasium reference (steps/s):
// BipedalWalker 6,022, Hardcore 5,982, LunarLander 36,189, LunarLanderContinuous 17,631.
#include <benchmark/benchmark.h>
#include <box2d/box2d.h>

#include <chrono>
#include <string>
#include <vector>

#include "envs/box2d/bipedal_walker_env.hpp"
#include "envs/box2d/box2d23_step.hpp"
#include "envs/box2d/lunar_lander_env.hpp"
#include "envs/registry.hpp"

namespace {

using namespace erts;

const b2World& world_of(const envs::Env& env) {
  if (auto* w = dynamic_cast<const envs::box2d::BipedalWalkerEnv*>(&env))
    return w->physics().world();
  return dynamic_cast<const envs::box2d::LunarLanderEnv&>(env).physics().world();
}

void BM_Box2dEnvStep(benchmark::State& state, const std::string& id) {
  envs::box2d::time_box2d_steps(true);  // for box2d_step_frac
  envs::EnvRegistry reg;
  envs::register_box2d_envs(reg);
  auto env = reg.make(id);
  std::vector<float> obs(env->observation_space().flat_size());
  const auto& as = env->action_space();
  std::vector<float> action(as.discrete ? 0 : as.flat_size());
  rng::Generator arng(1234);
  std::uint64_t seed = 0;
  double box2d_ms = 0;
  std::int64_t episodes = 0;
  env->reset(seed++, obs);
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    if (env->needs_reset()) {
      env->reset(seed++, obs);
      box2d_ms += world_of(*env).GetProfile().step;
      ++episodes;
    }
    envs::StepResult r;
    if (as.discrete) {
      r = env->step(static_cast<int>(arng.integers(0, as.n)), obs);
    } else {
      for (std::size_t i = 0; i < action.size(); ++i)
        action[i] = static_cast<float>(arng.uniform(as.low[i], as.high[i]));
      r = env->step(action, obs);
    }
    box2d_ms += world_of(*env).GetProfile().step;
    benchmark::DoNotOptimize(r);
  }
  const double wall_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  state.SetItemsProcessed(state.iterations());
  state.counters["box2d_step_frac"] = box2d_ms / wall_ms;
  state.counters["episodes"] = static_cast<double>(episodes);
}

BENCHMARK_CAPTURE(BM_Box2dEnvStep, BipedalWalker, std::string("BipedalWalker-v3"))->MinTime(3.0);
BENCHMARK_CAPTURE(BM_Box2dEnvStep, BipedalWalkerHardcore, std::string("BipedalWalkerHardcore-v3"))
    ->MinTime(3.0);
BENCHMARK_CAPTURE(BM_Box2dEnvStep, LunarLander, std::string("LunarLander-v3"))->MinTime(3.0);
BENCHMARK_CAPTURE(BM_Box2dEnvStep, LunarLanderContinuous,
                  std::string("LunarLanderContinuous-v3"))
    ->MinTime(3.0);

}  // namespace

BENCHMARK_MAIN();
