// Small hand-built studies for the report tests (no training): numbers chosen so that means,
// steps-to and never-reached cases can be checked by hand.
#pragma once
#include <string>
#include <vector>

#include "core/results.hpp"

namespace erts::reports::testing {

inline TrialResult make_trial(const std::string& cell, std::uint64_t seed,
                              const std::vector<double>& eval_return, const std::vector<double>& tau,
                              const std::vector<double>& signal) {
  TrialResult t;
  t.cell = cell;
  t.cell_id = "c" + std::to_string(std::hash<std::string>{}(cell) % 100000);
  t.trial_id = t.cell_id + "-s" + std::to_string(seed);
  t.seed = seed;
  t.status = "done";
  t.digest = "d" + std::to_string(seed);
  t.wall_s = 2.0 + static_cast<double>(seed);
  t.env_steps = 2000;
  t.config = {{"agent", {{"type", "dqn"}}}, {"env", {{"id", "CartPole-v1"}}}};
  for (std::size_t i = 0; i < eval_return.size(); ++i) {
    const double x = 500.0 * static_cast<double>(i + 1);
    t.log.series("eval_return").add(x, eval_return[i]);
    t.log.series("tau").add(x, tau[i]);
    t.log.series("signal").add(x, signal[i]);
  }
  return t;
}

// Three strategies x three seeds (one failed), eval points at 500, 1000, 1500, 2000 steps.
//   Fixed tau=0.1      peaks 260 230 290 (mean 260), steps_to(> 200) 1500 2000 1500
//   ERTS (kappa=2.0)   peaks 500 500 470 (mean 490), steps_to(> 200) 1000 1000 1000
//   Anneal 3.0 -> 0.2  seed 0 never exceeds 200, seed 1 at 2000, seed 2 failed
inline StudyResults small_study() {
  StudyResults r;
  r.study = "golden";
  r.title = "Golden study (2,000 steps)";
  r.manifest_path = "manifests/golden.yaml";
  r.cells = {"Fixed tau=0.1", "ERTS (kappa=2.0)", "Anneal 3.0 -> 0.2"};
  r.provenance = {{"git_commit", "0123abc"}, {"compiler", "GCC 12.2.0"}};
  const std::vector<double> fixed_tau(4, 0.1);
  r.trials.push_back(make_trial("Fixed tau=0.1", 0, {50, 150, 210, 260}, fixed_tau, {1.0, 0.8, 0.6, 0.5}));
  r.trials.push_back(make_trial("Fixed tau=0.1", 1, {60, 120, 190, 230}, fixed_tau, {1.2, 0.9, 0.7, 0.6}));
  r.trials.push_back(make_trial("Fixed tau=0.1", 2, {40, 180, 205, 290}, fixed_tau, {1.1, 0.7, 0.5, 0.4}));
  r.trials.push_back(make_trial("ERTS (kappa=2.0)", 0, {120, 260, 400, 500}, {2.0, 1.5, 1.0, 0.8}, {3.0, 2.0, 1.2, 0.9}));
  r.trials.push_back(make_trial("ERTS (kappa=2.0)", 1, {90, 210, 480, 500}, {2.0, 1.4, 0.9, 0.75}, {2.8, 1.8, 1.0, 0.8}));
  r.trials.push_back(make_trial("ERTS (kappa=2.0)", 2, {150, 300, 350, 470}, {2.0, 1.3, 0.8, 0.7}, {2.6, 1.6, 0.9, 0.7}));
  r.trials.push_back(make_trial("Anneal 3.0 -> 0.2", 0, {20, 60, 90, 110}, {3.0, 2.1, 1.1, 0.2}, {0, 0, 0, 0}));
  r.trials.push_back(make_trial("Anneal 3.0 -> 0.2", 1, {30, 80, 150, 210}, {3.0, 2.1, 1.1, 0.2}, {0, 0, 0, 0}));
  TrialResult failed = make_trial("Anneal 3.0 -> 0.2", 2, {}, {}, {});
  failed.status = "failed";
  failed.error = "tau is NaN at update 812";
  failed.wall_s = 0.5;
  failed.env_steps = 812;
  r.trials.push_back(failed);
  r.metrics = {"peak(eval_return)", "steps_to(eval_return > 200)", "final(tau)"};
  r.report = nlohmann::json::parse(R"json({
    "baseline": "Fixed tau=0.1",
    "tables": [{"name": "table1", "title": "Golden study (2,000 steps)", "row_header": "Strategy",
                "columns": [{"metric": "peak(eval_return)", "label": "Peak reward"},
                            {"metric": "steps_to(eval_return > 200)", "label": "Steps to > 200"},
                            {"metric": "final(tau)", "label": "Final tau"}]}],
    "paper": {"Fixed tau=0.1": {"peak(eval_return)": 289.2, "steps_to(eval_return>200)": 7000,
                                "final(tau)": 0.1},
              "ERTS (kappa=2.0)": {"peak(eval_return)": 500.0, "steps_to(eval_return > 200)": 3000,
                                   "final(tau)": 0.727},
              "Anneal 3.0 -> 0.2": {"steps_to(eval_return > 200)": "never"}},
    "plots": ["learning_curve(eval_return)", "trace(tau)"]
  })json");
  return r;
}

// Table 3's shape: factors strategy x env, two seeds each; peaks differ per env.
inline StudyResults grouped_study() {
  StudyResults r;
  r.study = "grouped";
  r.title = "Grouped study";
  const char* strategies[] = {"Fixed tau=1.0", "ERTS-advantage (kappa=0.5)"};
  const char* envs[] = {"CartPole-v1", "MountainCar-v0"};
  for (int si = 0; si < 2; ++si)
    for (int ei = 0; ei < 2; ++ei) {
      const std::string cell = std::string(strategies[si]) + " / " + envs[ei];
      r.cells.push_back(cell);
      for (std::uint64_t seed = 0; seed < 2; ++seed) {
        const double base = ei == 0 ? 400.0 + 50.0 * si : -160.0 + 4.0 * si;
        const double s = static_cast<double>(seed);
        TrialResult t = make_trial(cell, seed, {base - 100, base + 10 * s}, {1.0 + 0.3 * si, 1.0 + 0.34 * si},
                                   {0.8, 0.8});
        t.factors = {{"strategy", strategies[si]}, {"env", envs[ei]}};
        r.trials.push_back(t);
      }
    }
  r.metrics = {"peak(eval_return)", "final(tau)"};
  r.report = nlohmann::json::parse(R"json({
    "tables": [{"name": "table3", "title": "Grouped study", "rows": "strategy", "row_header": "Strategy",
                "group_by": "env", "baseline": "Fixed tau=1.0",
                "columns": [{"metric": "peak(eval_return)", "label": "Peak"},
                            {"metric": "final(tau)", "label": "Final tau"}],
                "paper": {"CartPole-v1": {"Fixed tau=1.0": {"peak(eval_return)": 446.2, "final(tau)": 1.0}},
                          "MountainCar-v0": {"Fixed tau=1.0": {"peak(eval_return)": -151.0}}}}]
  })json");
  return r;
}

// A kappa sweep: factor kappa in {0.5, 1, 2}, three seeds; peak rises with kappa.
inline StudyResults sweep_study() {
  StudyResults r;
  r.study = "sweep";
  r.title = "Kappa sweep";
  const char* kappas[] = {"0.5", "1", "2"};
  for (int k = 0; k < 3; ++k) {
    const std::string cell = std::string("kappa=") + kappas[k];
    r.cells.push_back(cell);
    for (std::uint64_t seed = 0; seed < 3; ++seed) {
      const double s = static_cast<double>(seed);
      TrialResult t = make_trial(cell, seed, {100 + 50.0 * k, 200 + 80.0 * k + 10 * s, 250 + 100.0 * k - 5 * s},
                                 {2.0, 1.5, 1.2}, {1.5, 1.2, 1.0 + 0.1 * s});
      t.factors = {{"kappa", kappas[k]}};
      r.trials.push_back(t);
    }
  }
  r.metrics = {"peak(eval_return)"};
  r.report = nlohmann::json::parse(R"json({
    "plots": [{"type": "sweep", "metric": "peak(eval_return)", "param": "kappa", "log_x": true,
               "marker": "final(signal)"}]
  })json");
  return r;
}

}  // namespace erts::reports::testing
