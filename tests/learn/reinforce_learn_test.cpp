// Does reinforce learn? manifests/reinforce_cartpole.yaml's "REINFORCE" cell (the agent's
// defaults: PyTorch's reinforce.py settings), seeds 0-9, 100,000 env steps: the median over
// seeds of the best rolling-50 training return must reach 450. Measured with this build:
// median 500.0 (every seed's best between 492.6 and 500). A uniform random policy scores
// about 22. A mutation measured against this check (run once, then reverted): the loss's
// sign flipped in ReinforceAgent::loss (dloss_dlogp = +adv) gives a median of 13.5.
// Seeded and deterministic, never retried: a failure means learning broke.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "reports/metrics.hpp"
#include "study/manifest.hpp"
#include "study/runner.hpp"

namespace {
using namespace erts;

TEST(ReinforceLearns, CartPoleMedianBestRolling50ReturnReaches450) {
  const study::StudySpec spec =
      study::load_study(std::string(ERTS_SOURCE_DIR) + "/manifests/reinforce_cartpole.yaml");
  std::vector<double> best;
  for (const study::Trial& trial : spec.trials()) {
    if (trial.cell->label != "REINFORCE") continue;
    const TrialResult r = study::run_trial(trial, spec.eval, study::default_registries());
    EXPECT_EQ(r.status, "done") << "seed " << trial.seed << ": " << r.error;
    const double b = reports::evaluate("best_rolling_mean(50, return)", r.log);
    std::printf("seed %llu: best rolling-50 return %.1f, %.0f env steps/s\n",
                static_cast<unsigned long long>(trial.seed), b,
                static_cast<double>(r.env_steps) / r.wall_s);
    best.push_back(b);
  }
  ASSERT_EQ(best.size(), 10u);
  std::sort(best.begin(), best.end());
  const double median = 0.5 * (best[4] + best[5]);
  std::printf("median best rolling-50 return over 10 seeds: %.1f\n", median);
  EXPECT_GE(median, 450.0);
}

}  // namespace
