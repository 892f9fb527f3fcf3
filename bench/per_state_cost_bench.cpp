// The per-state models' cost split (docs/performance.md): in a ppo trial with per-state ERTS
// (erts_per_state, world_model dynamics, uncertainty state_uncertainty_net at their defaults), the
// wall time spent training the world model (and computing its chained errors) and the uncertainty
// net, against the policy's own update (ppo's wall_policy_update_s), summed over the trial's
// rollouts. The models must not cost more than the policy update: counter models_over_policy < 1.
// CleanRL's ppo_continuous_action.py settings (1 env x 2048 steps, 10 epochs x 32 minibatches, MLP
// 64x64) with observation normalisation, 4 rollouts; and the same with the LSTM 128 torso of Table
// 4's full stack (num_minibatches 1: a minibatch is whole env rollouts).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "study/manifest.hpp"
#include "study/runner.hpp"

namespace {
using namespace erts;

double total(const TrialLog& log, const char* k) {
  const Series* s = log.find(k);
  double t = 0;
  if (s)
    for (double y : s->y) t += y;
  return t;
}

void BM_PerStateCost(benchmark::State& state, const std::string& env, const std::string& torso,
                     int minibatches) {
  const auto path = std::filesystem::temp_directory_path() / "erts_per_state_cost.yaml";
  {
    std::ofstream f(path);
    f << "study: per_state_cost\nbase:\n  env: {id: " << env << "}\n"
      << "  agent: {type: ppo, num_envs: 1, num_steps: 2048, num_minibatches: " << minibatches
      << ", update_epochs: 10}\n"
      << "  torso: " << torso << "\n  normalize: {type: running}\n"
      << "  temperature: {type: erts_per_state}\n  world_model: {type: dynamics}\n"
      << "  uncertainty: {type: state_uncertainty_net}\n  budget: {env_steps: 8192}\n"
      << "design: {type: variants, variants: {a: {}}}\nseeds: 1\n";
  }
  const study::StudySpec spec = study::load_study(path.string());
  double pol = 0, wm = 0, un = 0, wall = 0;
  for (auto _ : state) {
    const TrialResult r = study::run_trial(spec.trials().front(), spec.eval, study::default_registries());
    if (r.status != "done") state.SkipWithError(r.error.c_str());
    pol = total(r.log, "wall_policy_update_s");
    wm = total(r.log, "wall_world_model_s");
    un = total(r.log, "wall_uncertainty_s");
    wall = r.wall_s;
  }
  state.counters["policy_update_s"] = pol;
  state.counters["world_model_s"] = wm;
  state.counters["uncertainty_s"] = un;
  state.counters["trial_s"] = wall;
  state.counters["models_over_policy"] = (wm + un) / pol;
  std::filesystem::remove(path);
}

BENCHMARK_CAPTURE(BM_PerStateCost, pendulum_mlp64, std::string("Pendulum-v1"),
                  std::string("{type: mlp, width: 64, depth: 2}"), 32)
    ->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(BM_PerStateCost, walker_mlp64, std::string("BipedalWalker-v3"),
                  std::string("{type: mlp, width: 64, depth: 2}"), 32)
    ->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(BM_PerStateCost, walker_lstm128, std::string("BipedalWalker-v3"),
                  std::string("{type: lstm, hidden: 128}"), 1)
    ->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
