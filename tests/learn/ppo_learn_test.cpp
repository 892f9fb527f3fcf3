// Does ppo learn? Seeded, deterministic, never retried (a failure means learning broke).
//
// 1. Discrete: manifests/ppo_cartpole.yaml (the RL Zoo's CartPole-v1 hyperparameters), seeds
//    0-4, 100,000 env steps: the median over seeds of the final rolling-10 training return
//    (raw, unnormalised) must reach 450 (the check allows up to 150,000 steps).
// 2. Continuous: manifests/ppo_pendulum.yaml (the Zoo's Pendulum-v1 hyperparameters without
//    gSDE), seeds 0-4, 200,000 env steps: the median final rolling-10 return must reach -400.
//    A uniform random policy scores about -1,200 (tests/testdata random_episodes.json: Gymnasium's
//    mean -1,229). Measured with this build: median -173.7 (seeds -151 to -552 at 200k steps).
//    A mutation measured against this check (run once, then reverted): the advantage's sign
//    flipped in ppo_actor_critic.cpp's loss_grads (objective->loss(..., -adv[j], ...)) gives a
//    median of -1,840.5, far below the floor (worse than random: it learns to avoid the top).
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

double median_final(const std::string& manifest, double* min_out = nullptr) {
  const study::StudySpec spec = study::load_study(std::string(ERTS_SOURCE_DIR) + "/" + manifest);
  std::vector<double> finals;
  for (const study::Trial& trial : spec.trials()) {
    const TrialResult r = study::run_trial(trial, spec.eval, study::default_registries());
    EXPECT_EQ(r.status, "done") << "seed " << trial.seed << ": " << r.error;
    const double f = reports::evaluate("mean_last(10, return)", r.log);
    std::printf("seed %llu: final rolling-10 return %.1f, %.0f env steps/s\n",
                static_cast<unsigned long long>(trial.seed), f,
                static_cast<double>(r.env_steps) / r.wall_s);
    finals.push_back(f);
  }
  EXPECT_EQ(finals.size(), 5u);
  if (finals.size() != 5u) return -1e300;
  std::sort(finals.begin(), finals.end());
  if (min_out) *min_out = finals.front();
  std::printf("median final rolling-10 return over 5 seeds: %.1f\n", finals[2]);
  return finals[2];
}

TEST(PpoLearns, CartPoleMedianFinalRolling10ReturnReaches450) {
  EXPECT_GE(median_final("manifests/ppo_cartpole.yaml"), 450.0);
}

TEST(PpoLearns, PendulumContinuousMedianFinalRolling10ReturnReachesMinus400) {
  EXPECT_GE(median_final("manifests/ppo_pendulum.yaml"), -400.0);
}

}  // namespace
