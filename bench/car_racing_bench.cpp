// CarRacing-v3 on one core: steps per second of the env (physics + the 96x96x3 observation,
// random actions, auto-reset with its track generation included, as Gymnasium's throughput.json
// measures it: 184 steps/s on this machine kind), and the same split into its two parts on the
// same states: the physics step alone and the rasteriser alone (render_car_racing_state), so
// the rasteriser's share of a step is their ratio in one run; each with render exact (argument
// 0: Gymnasium's pixels) and fast (1: coverage straight into 96x96). The target
// (docs/performance.md): >= 20x Gymnasium's 184 steps/s with rendering.
#include <benchmark/benchmark.h>

#include <array>
#include <cstdint>
#include <vector>

#include "envs/box2d/car_racing_env.hpp"
#include "envs/box2d/car_racing_render.hpp"
#include "envs/registry.hpp"
#include "envs/rng/generator.hpp"

namespace {

using namespace erts;

std::array<double, 3> random_action(rng::Generator& g) {
  return {g.uniform(-1.0, 1.0), g.uniform(0.0, 1.0), g.uniform(0.0, 1.0)};
}

// One physics step with a random action; a new track after a termination or at the env's
// 1,000-step time limit (t counts the episode's steps).
void advance(envs::box2d::CarRacingPhysics& phys, rng::Generator& arng, rng::Generator& np_random, int& t) {
  if (++t == 1000) {
    t = 0;
    phys.reset(np_random);
  }
  auto o = phys.step_continuous(random_action(arng));
  if (o.terminated) {
    t = 0;
    phys.reset(np_random);
  }
  benchmark::DoNotOptimize(o);
}

// state.range(0): 0 render exact (Gymnasium's pixels), 1 render fast (coverage).
void BM_CarRacingEnvStep(benchmark::State& state) {
  envs::EnvRegistry reg;
  envs::register_box2d_envs(reg);
  auto env = reg.make("CarRacing-v3", {{"render", {state.range(0) ? "fast" : "exact", "bench"}}}, "bench");
  std::vector<float> obs(env->observation_space().flat_size());
  rng::Generator arng(1234);
  std::uint64_t seed = 0;
  env->reset(seed++, obs);
  std::vector<float> a(3);
  for (auto _ : state) {
    if (env->needs_reset()) env->reset(seed++, obs);
    const auto r = random_action(arng);
    for (int i = 0; i < 3; ++i) a[static_cast<std::size_t>(i)] = static_cast<float>(r[static_cast<std::size_t>(i)]);
    auto res = env->step(a, obs);
    benchmark::DoNotOptimize(res);
  }
  state.SetItemsProcessed(state.iterations());
}

// The physics alone: CarRacingPhysics stepped with the same kind of actions; a new track every
// 1,000 steps (the env's time limit).
void BM_CarRacingPhysicsStep(benchmark::State& state) {
  envs::box2d::CarRacingConfig cfg;
  envs::box2d::CarRacingPhysics phys(cfg);
  rng::Generator arng(1234), np_random(0);
  phys.reset(np_random);
  int t = 0;
  for (auto _ : state) advance(phys, arng, np_random, t);
  state.SetItemsProcessed(state.iterations());
}

// The rasteriser alone, on states 0, 50, ..., 950 steps into an episode (frames after the zoom-in
// of the first second and later ones, as an episode has them).
void BM_CarRacingRender(benchmark::State& state) {
  envs::box2d::CarRacingConfig cfg;
  envs::box2d::CarRacingPhysics phys(cfg);
  rng::Generator arng(1234), np_random(0);
  phys.reset(np_random);
  std::array<std::uint8_t, 96 * 96 * 3> frame{};
  int t = 0;
  for (auto _ : state) {
    state.PauseTiming();
    for (int k = 0; k < 50; ++k) advance(phys, arng, np_random, t);
    state.ResumeTiming();
    if (state.range(0)) envs::box2d::render_car_racing_state_fast(phys, frame);
    else envs::box2d::render_car_racing_state(phys, frame);
    benchmark::DoNotOptimize(frame.data());
  }
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK(BM_CarRacingEnvStep)->Arg(0)->Arg(1)->MinTime(3.0);
BENCHMARK(BM_CarRacingPhysicsStep)->MinTime(3.0);
BENCHMARK(BM_CarRacingRender)->Arg(0)->Arg(1)->MinTime(3.0);

}  // namespace

BENCHMARK_MAIN();
