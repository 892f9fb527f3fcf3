// Steps per second of each classic-control env on one core: random actions (pre-drawn from the
// project's numpy-compatible Generator, so drawing costs nothing in the loop), auto-reset on
// terminated/truncated as Gymnasium's throughput reference does
// (tests/data/gymnasium/throughput.json). The loop calls Env::step through the base
// class, as the study's runner does: one virtual call per step.
#include <benchmark/benchmark.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "envs/registry.hpp"
#include "envs/rng/generator.hpp"

namespace {
using erts::envs::Env;

constexpr int kActions = 4096;  // a power of two: the ring index is a mask
constexpr int kBatch = 1024;    // steps per benchmark iteration

const erts::envs::EnvRegistry& classic() {
  static const erts::envs::EnvRegistry r = [] {
    erts::envs::EnvRegistry x;
    erts::envs::register_classic_envs(x);
    return x;
  }();
  return r;
}

void BM_EnvStep(benchmark::State& state, const std::string& id, const erts::RawParams& params) {
  std::unique_ptr<Env> env = classic().make(id, params);
  const auto& as = env->action_space();
  const int dim = as.flat_size();
  std::vector<float> obs(env->observation_space().flat_size());
  std::vector<int> discrete(kActions);
  std::vector<float> box(static_cast<std::size_t>(kActions) * dim);
  erts::rng::Generator g(2024);
  for (int i = 0; i < kActions; ++i) {
    if (as.discrete)
      discrete[i] = static_cast<int>(g.integers(0, as.n));
    else
      for (int k = 0; k < dim; ++k) box[i * dim + k] = static_cast<float>(g.uniform(as.low[k], as.high[k]));
  }
  env->reset(0, obs);
  std::size_t t = 0;
  long episodes = 0;
  double sum = 0;
  for (auto _ : state) {
    for (int k = 0; k < kBatch; ++k, ++t) {
      if (env->needs_reset()) {
        env->reset(std::nullopt, obs);
        ++episodes;
      }
      const std::size_t i = t & (kActions - 1);
      const auto r = as.discrete ? env->step(discrete[i], obs)
                                 : env->step(std::span<const float>(&box[i * dim], dim), obs);
      sum += r.reward;
    }
    benchmark::DoNotOptimize(sum);
    benchmark::DoNotOptimize(obs.data());
  }
  const double steps = static_cast<double>(state.iterations()) * kBatch;
  state.SetItemsProcessed(static_cast<std::int64_t>(steps));
  state.counters["steps_per_s"] = benchmark::Counter(steps, benchmark::Counter::kIsRate);
  state.counters["episodes"] = static_cast<double>(episodes);
}

void register_all() {
  for (const char* id : {"CartPole-v1", "MountainCar-v0", "MountainCarContinuous-v0", "Acrobot-v1",
                         "Pendulum-v1"})
    benchmark::RegisterBenchmark(id, BM_EnvStep, std::string(id), erts::RawParams{});
  // The CVODE integrator option, for scale (default tolerances rtol 1e-8, atol 1e-10).
  for (const char* id : {"CartPole-v1", "Acrobot-v1", "Pendulum-v1"})
    benchmark::RegisterBenchmark((std::string(id) + "/integrator:cvode").c_str(), BM_EnvStep,
                                 std::string(id),
                                 erts::RawParams{{"integrator", {"cvode", "bench"}}});
  benchmark::RegisterBenchmark("MountainCar-v0/reward_shaping", BM_EnvStep,
                               std::string("MountainCar-v0"),
                               erts::RawParams{{"reward_shaping", {"true", "bench"}}});
}

}  // namespace

int main(int argc, char** argv) {
  register_all();  // explicit registration (docs/architecture.md), not static initialisers
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
