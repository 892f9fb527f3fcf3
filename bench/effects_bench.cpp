// The effects analysis at scale (docs/performance.md): a synthetic 2^12-cell, 10-seed study
// (40,960 trials) with every two-way interaction: 1 + 12 + 66 = 79 effects, 299 indicator
// columns. One iteration = the whole analyse_effects call (SuiteSparseQR fit, 78 contrasts with
// their standard errors, Type II sums of squares of every term, t-intervals).
//   build/effects_bench --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <random>

#include "reports/effects.hpp"

namespace {

erts::reports::EffectsProblem big_problem() {
  using erts::reports::EffectsProblem;
  EffectsProblem p;
  const int k = 12, seeds = 10;
  for (int i = 0; i < k; ++i) {
    std::string name = "f";
    name += std::to_string(i);
    p.factors.push_back(name);
    p.levels.push_back({"lo", "hi"});
  }
  for (int s = 0; s < seeds; ++s) p.seeds.push_back(std::to_string(s));
  std::mt19937_64 rng(12);
  std::normal_distribution<double> n01(0, 1);
  std::vector<double> main(k), block(seeds);
  for (double& m : main) m = n01(rng);
  for (double& b : block) b = n01(rng);
  for (int c = 0; c < (1 << k); ++c)
    for (int s = 0; s < seeds; ++s) {
      EffectsProblem::Obs o;
      double y = block[static_cast<std::size_t>(s)] + n01(rng);
      for (int i = 0; i < k; ++i) {
        o.level.push_back((c >> i) & 1);
        y += 0.5 * main[static_cast<std::size_t>(i)] * (o.level.back() ? 1 : -1);
      }
      y += 0.25 * (o.level[0] ? 1 : -1) * (o.level[1] ? 1 : -1);
      o.seed = s;
      o.y = y;
      p.obs.push_back(o);
    }
  return p;
}

void BM_Effects2to12x10Seeds(benchmark::State& state) {
  const auto p = big_problem();
  std::size_t effects = 0;
  for (auto _ : state) {
    auto r = erts::reports::analyse_effects(p, 2);
    effects = r.effects.size();
    benchmark::DoNotOptimize(r);
  }
  state.counters["rows"] = static_cast<double>(p.obs.size());
  state.counters["effects"] = static_cast<double>(effects + 1);  // + the intercept
}
BENCHMARK(BM_Effects2to12x10Seeds)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
