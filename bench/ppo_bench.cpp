// PPO's end-to-end throughput on BipedalWalker-v3, one core (docs/performance.md): env steps
// per second of a whole trial (rollout + update, as study::run_trial runs it from a manifest)
// against the same build's env-only steps per second (the walker stepped with uniform random
// actions, auto-reset, as box2d_bench does it).
//
//   BM_WalkerEnvOnly   the walker alone, kSteps steps per iteration
//   BM_PpoMlp          ppo, CleanRL ppo_continuous_action.py defaults (MLP 64x64 tanh, separate
//                      actor and critic, num_envs 1, num_steps 2048, num_minibatches 32,
//                      update_epochs 10, normalize running): 2 rollouts = kSteps env steps
//   BM_PpoLstm         ppo with torso lstm hidden 128 (shared critic), num_envs 4, num_steps
//                      512, num_minibatches 4, update_epochs 10: 2 rollouts = kSteps env steps
//   BM_PpoWalkerHeadline  the recurrent stack of manifests/walker_headline.yaml (lstm 128,
//                      8 envs x 256 steps, 4 minibatches, 10 epochs, prioritized replay,
//                      per-state ERTS with its world model and uncertainty net), its seed-0
//                      trial for kHeadlineSteps env steps (20 rollouts). Two builds' speeds on
//                      it: bench/ab_throughput.sh with that manifest (docs/performance.md).
//   BM_PpoMlpRatio     env-only and BM_PpoMlp's trial alternated kRounds times; counter `ratio`
//                      (and a printed line) is the median of the per-round ratios
//                      (PPO steps/s / env-only steps/s). The target is >= 0.8.
//                      `cpu_ratio` is the same from this thread's CPU time, which a core
//                      shared with other processes distorts less than wall time.
//
// Counter env_steps_per_s is wall-clock (UseRealTime); the CPU column shows the CPU time. A
// trial's time includes building the env and the networks (a few ms against seconds).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <time.h>
#include <unistd.h>

#include "envs/registry.hpp"
#include "study/manifest.hpp"
#include "study/runner.hpp"

namespace {

using namespace erts;
using Clock = std::chrono::steady_clock;

constexpr int kSteps = 4096;  // 2 rollouts of 2048 (mlp) or 2 of 4 x 512 (lstm)
constexpr int kRounds = 3;
constexpr int kHeadlineSteps = 40960;

const char* const kMlp =
    "  agent: {type: ppo, num_envs: 1, num_steps: 2048, num_minibatches: 32, update_epochs: 10}\n"
    "  torso: {type: mlp, width: 64, depth: 2, activation: tanh}\n";
const char* const kLstm =
    "  agent: {type: ppo, num_envs: 4, num_steps: 512, num_minibatches: 4, update_epochs: 10}\n"
    "  torso: {type: lstm, hidden: 128}\n";

// The study of one PPO trial on the walker, loaded from a manifest written to a temp file.
study::StudySpec load_ppo(const char* agent_and_torso) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("erts_ppo_bench_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path manifest = dir / "ppo_bench.yaml";
  {
    std::ofstream f(manifest);
    f << "study: ppo-bench\n"
         "base:\n"
         "  env: {id: BipedalWalker-v3}\n"
      << agent_and_torso
      << "  advantage: {type: gae, gamma: 0.99, lambda: 0.95}\n"
         "  normalize: {type: running}\n"
         "  budget: {env_steps: "
      << kSteps
      << "}\n"
         "design: {type: variants, variants: {\"bench\": {}}}\n"
         "seeds: 1\n"
         "eval: {every: 0}\n";
  }
  study::StudySpec spec = study::load_study(manifest.string());
  std::filesystem::remove_all(dir);
  return spec;
}

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// One trial of `steps` env steps; returns its wall seconds (measured here, around run_trial).
double run_ppo(const study::StudySpec& spec, int steps = kSteps) {
  const std::vector<study::Trial> trials = spec.trials();
  const auto t0 = Clock::now();
  const TrialResult r = study::run_trial(trials.at(0), spec.eval, study::default_registries());
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  if (r.status != "done") throw std::runtime_error("ppo_bench: trial " + r.status + ": " + r.error);
  if (r.env_steps != steps) throw std::runtime_error("ppo_bench: unexpected env step count");
  return s;
}

// The walker stepped alone: kSteps steps with uniform random actions, auto-reset.
struct Walker {
  envs::EnvRegistry reg;
  std::unique_ptr<envs::Env> env;
  std::vector<float> obs, action;
  rng::Generator arng{1234};
  std::uint64_t seed = 0;
  Walker() {
    envs::register_box2d_envs(reg);
    env = reg.make("BipedalWalker-v3");
    obs.resize(static_cast<std::size_t>(env->observation_space().flat_size()));
    action.resize(static_cast<std::size_t>(env->action_space().flat_size()));
    env->reset(seed++, obs);
  }
  double run(int steps) {
    const auto& as = env->action_space();
    const auto t0 = Clock::now();
    for (int s = 0; s < steps; ++s) {
      if (env->needs_reset()) env->reset(seed++, obs);
      for (std::size_t i = 0; i < action.size(); ++i)
        action[i] = static_cast<float>(arng.uniform(as.low[i], as.high[i]));
      envs::StepResult r = env->step(action, obs);
      benchmark::DoNotOptimize(r);
    }
    return std::chrono::duration<double>(Clock::now() - t0).count();
  }
};

void set_rate(benchmark::State& state) {
  state.SetItemsProcessed(state.iterations() * kSteps);
  state.counters["env_steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * kSteps), benchmark::Counter::kIsRate);
}

void BM_WalkerEnvOnly(benchmark::State& state) {
  Walker w;
  for (auto _ : state) w.run(kSteps);
  set_rate(state);
}

void BM_PpoMlp(benchmark::State& state) {
  const study::StudySpec spec = load_ppo(kMlp);
  for (auto _ : state) run_ppo(spec);
  set_rate(state);
}

void BM_PpoLstm(benchmark::State& state) {
  const study::StudySpec spec = load_ppo(kLstm);
  for (auto _ : state) run_ppo(spec);
  set_rate(state);
}

void BM_PpoWalkerHeadline(benchmark::State& state) {
  const study::StudySpec spec =
      study::load_study(std::string(ERTS_SOURCE_DIR) + "/manifests/walker_headline.yaml",
                        {"budget.env_steps=" + std::to_string(kHeadlineSteps)}, 1);
  for (auto _ : state) run_ppo(spec, kHeadlineSteps);
  state.SetItemsProcessed(state.iterations() * kHeadlineSteps);
  state.counters["env_steps_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * kHeadlineSteps), benchmark::Counter::kIsRate);
}

void BM_PpoMlpRatio(benchmark::State& state) {
  const study::StudySpec spec = load_ppo(kMlp);
  Walker w;
  for (auto _ : state) {
    std::vector<double> ratios, cpu_ratios;
    for (int k = 0; k < kRounds; ++k) {
      double c0 = thread_cpu_s();
      const double e = kSteps / w.run(kSteps);
      const double ec = kSteps / (thread_cpu_s() - c0);
      c0 = thread_cpu_s();
      const double p = kSteps / run_ppo(spec);
      const double pc = kSteps / (thread_cpu_s() - c0);
      ratios.push_back(p / e);
      cpu_ratios.push_back(pc / ec);
      std::printf("round %d: env-only %.0f steps/s (cpu %.0f), ppo mlp %.0f steps/s (cpu %.0f), "
                  "ratio %.3f (cpu %.3f)\n",
                  k, e, ec, p, pc, p / e, pc / ec);
    }
    std::sort(ratios.begin(), ratios.end());
    std::sort(cpu_ratios.begin(), cpu_ratios.end());
    const double median = ratios[kRounds / 2], cpu_median = cpu_ratios[kRounds / 2];
    std::printf("median ratio ppo mlp / env-only: %.3f wall, %.3f cpu (target >= 0.8)\n",
                median, cpu_median);
    state.counters["ratio"] = median;
    state.counters["cpu_ratio"] = cpu_median;
  }
}

BENCHMARK(BM_WalkerEnvOnly)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_PpoMlp)->UseRealTime()->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_PpoLstm)->UseRealTime()->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_PpoWalkerHeadline)->UseRealTime()->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_PpoMlpRatio)->UseRealTime()->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
