// Does dqn learn? CartPole-v1 with the defaults of manifests/defaults/dqn.yaml, seeds 0..9;
// the median over seeds of each trial's peak evaluation mean (10 episodes per evaluation
// point) must reach a floor.
//
// 1. The learn check: fixed tau 1.0 reaches a median peak of at least 400. A floor alone fixes no
//    budget or evaluation policy. With Table 1's protocol (10,000 steps, behaviour policy) it
//    cannot: softmax(Q / 1) over CartPole's small Q-gaps stays close to a coin flip, so the
//    behaviour policy's return stays low however well the network has learned (measured:
//    median peak 138.8 at 60,000 steps). What the check is for, "fails when
//    learning breaks", is a property of the Q-network, so it is evaluated greedily, over 60,000
//    steps: measured median peak 500.0 (seeds at 165.8, 378.8, 475.8, 491.3 and six at 500;
//    at 40,000 steps the median is 388, below the floor).
// 2. Table 1's own protocol (10,000 steps, behaviour policy, every 500 steps) with fixed tau
//    0.1, whose behaviour policy is nearly greedy: median peak at least 150 (measured 239.6; a
//    uniform random policy scores about 22).
//
// Seeded and deterministic: the same build gives the same numbers every run. Never retried: a
// failure means learning broke (or the defaults changed), not bad luck.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "study/manifest.hpp"
#include "study/runner.hpp"

namespace {
using namespace erts;

struct LearnCheck {
  double tau;
  int env_steps;
  int eval_every;
  const char* policy;
};

// Runs seeds 0..9 and returns the median of the trials' peak evaluation means.
double median_peak(const LearnCheck& c) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("erts_dqn_learn_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path manifest = dir / "dqn_learn.yaml";
  {
    std::ofstream f(manifest);
    f << "study: dqn-learn\n"
         "include: [" ERTS_SOURCE_DIR "/manifests/defaults/dqn.yaml]\n"
         "base:\n"
         "  env: {id: CartPole-v1}\n"
      << "  temperature: {type: fixed, tau: " << c.tau << "}\n"
      << "  budget: {env_steps: " << c.env_steps << "}\n"
      << "design: {type: variants, variants: {\"check\": {}}}\n"
         "seeds: 10\n"
      << "eval: {every: " << c.eval_every << ", episodes: 10, policy: " << c.policy << "}\n";
  }
  const study::StudySpec spec = study::load_study(manifest.string());
  std::filesystem::remove_all(dir);
  EXPECT_EQ(spec.cells.size(), 1u);

  std::vector<double> peaks;
  for (const study::Trial& trial : spec.trials()) {
    const TrialResult r = study::run_trial(trial, spec.eval, study::default_registries());
    EXPECT_EQ(r.status, "done") << "seed " << trial.seed << ": " << r.error;
    const Series* ev = r.log.find("eval_return");
    if (ev == nullptr) {
      ADD_FAILURE() << "seed " << trial.seed << ": no eval_return curve";
      return 0.0;
    }
    EXPECT_EQ(ev->y.size(), static_cast<std::size_t>(c.env_steps / c.eval_every));
    const double peak = *std::max_element(ev->y.begin(), ev->y.end());
    std::printf("seed %llu: peak eval return %.1f, final %.1f, %.0f env steps/s\n",
                static_cast<unsigned long long>(trial.seed), peak, ev->y.back(),
                static_cast<double>(r.env_steps) / r.wall_s);
    peaks.push_back(peak);
  }
  EXPECT_EQ(peaks.size(), 10u);
  if (peaks.size() != 10u) return 0.0;
  std::sort(peaks.begin(), peaks.end());
  const double median = 0.5 * (peaks[4] + peaks[5]);
  std::printf("median peak eval return over 10 seeds: %.1f\n", median);
  return median;
}

TEST(DqnLearns, CartPoleFixedTau1GreedyMedianPeakReaches400) {
  EXPECT_GE(median_peak({.tau = 1.0, .env_steps = 60000, .eval_every = 2000, .policy = "greedy"}),
            400.0);
}

TEST(DqnLearns, CartPoleFixedTau01Table1ProtocolMedianPeakReaches150) {
  EXPECT_GE(median_peak({.tau = 0.1, .env_steps = 10000, .eval_every = 500, .policy = "behaviour"}),
            150.0);
}

}  // namespace
