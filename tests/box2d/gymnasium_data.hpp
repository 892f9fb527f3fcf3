// Shared helpers of the Box2D tests: loading the Gymnasium recordings of
// tests/data/gymnasium/ (see tests/data/README.md) and replaying them through an Env.
#pragma once
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "envs/env.hpp"
#include "envs/registry.hpp"
#include "tests/common/testdata.hpp"

namespace erts::envs::box2d_test {

inline std::string data_path(const std::string& file) { return erts_test::gym_path(file); }
inline nlohmann::json load_json(const std::string& file) { return erts_test::load_gym_json(file); }
inline std::vector<nlohmann::json> load_jsonl(const std::string& file) {
  return erts_test::load_gym_jsonl(file);
}

inline std::unique_ptr<Env> make_env(const std::string& id) {
  EnvRegistry r;
  register_box2d_envs(r);
  return r.make(id);
}

inline double max_abs_diff(const std::vector<float>& a, const nlohmann::json& b) {
  double m = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    m = std::max(m, std::abs(double(a[i]) - double(static_cast<float>(b[i].get<double>()))));
  return m;
}

// One recorded rollout replayed: the reset observation's error and the number of leading steps
// whose observation (every component), reward and flags all agree within `tol`.
struct Replay {
  std::uint64_t seed = 0;
  int recorded_steps = 0;
  double reset_error = 0;
  int matched = 0;
  double first_error = 0;  // worst observation error of the first unmatched step
};

inline Replay replay(Env& env, const nlohmann::json& rec, double tol) {
  Replay r;
  r.seed = rec["seed"].get<std::uint64_t>();
  std::vector<float> obs(env.observation_space().flat_size());
  env.reset(r.seed, obs);
  r.reset_error = max_abs_diff(obs, rec["reset_obs"]);
  const auto& actions = rec["actions"];
  r.recorded_steps = static_cast<int>(actions.size());
  bool matching = true;
  for (int t = 0; t < r.recorded_steps && matching; ++t) {
    StepResult s;
    if (env.action_space().discrete) {
      s = env.step(actions[t].get<int>(), obs);
    } else {
      std::vector<float> a;
      for (const auto& v : actions[t]) a.push_back(static_cast<float>(v.get<double>()));
      s = env.step(a, obs);
    }
    const double err = max_abs_diff(obs, rec["obs"][t]);
    const double rerr = std::abs(s.reward - rec["rewards"][t].get<double>());
    if (err <= tol && rerr <= tol && s.terminated == rec["terminated"][t].get<bool>() &&
        s.truncated == rec["truncated"][t].get<bool>()) {
      ++r.matched;
    } else {
      r.first_error = err;
      matching = false;
    }
  }
  return r;
}

}  // namespace erts::envs::box2d_test

namespace erts::envs::box2d_test {

// Per step index t, how many recorded rollouts still match at t (the divergence curve).
inline std::vector<int> divergence_curve(const std::vector<Replay>& rs) {
  int longest = 0;
  for (const auto& r : rs) longest = std::max(longest, r.recorded_steps);
  std::vector<int> alive(longest, 0);
  for (const auto& r : rs)
    for (int t = 0; t < r.matched; ++t) ++alive[t];
  return alive;
}

inline void print_replays(const std::string& id, const std::vector<Replay>& rs, double tol) {
  std::printf("%s replay (tol %g):", id.c_str(), tol);
  for (const auto& r : rs)
    std::printf(" seed %llu: reset err %.2g, %d/%d steps matched;", (unsigned long long)r.seed,
                r.reset_error, r.matched, r.recorded_steps);
  const auto curve = divergence_curve(rs);
  std::printf("\n%s rollouts matching at step t (every 10th t):", id.c_str());
  for (std::size_t t = 0; t < curve.size(); t += 10) std::printf(" t%zu:%d", t, curve[t]);
  std::printf("\n");
}

// Per-episode agreement with Gymnasium's recorded returns and lengths: the episodes of the
// same length whose return is within `tol` of Gymnasium's, and the largest return gap among
// those of the same length.
struct EpisodeAgreement {
  int same = 0;
  double max_gap = 0;
};
inline EpisodeAgreement episode_agreement(const std::vector<double>& returns,
                                          const std::vector<int>& lengths,
                                          const nlohmann::json& ref_returns,
                                          const nlohmann::json& ref_lengths, double tol) {
  EpisodeAgreement a;
  for (std::size_t i = 0; i < returns.size(); ++i) {
    if (lengths[i] != ref_lengths[i].get<int>()) continue;
    const double gap = std::abs(returns[i] - ref_returns[i].get<double>());
    a.max_gap = std::max(a.max_gap, gap);
    if (gap <= tol) ++a.same;
  }
  return a;
}

// Mean and sample standard deviation.
struct Stats {
  double mean = 0, sd = 0;
  int n = 0;
};
inline Stats stats(const std::vector<double>& v) {
  Stats s;
  s.n = static_cast<int>(v.size());
  for (double x : v) s.mean += x;
  s.mean /= s.n;
  for (double x : v) s.sd += (x - s.mean) * (x - s.mean);
  s.sd = std::sqrt(s.sd / (s.n - 1));
  return s;
}

// Tolerance of a two-sample comparison of means at about the 99.9% level (|z| < 3.3): what 100
// episodes on each side support.
inline double two_sample_tolerance(const Stats& a, double ref_sd, int ref_n) {
  return 3.3 * std::sqrt(a.sd * a.sd / a.n + ref_sd * ref_sd / ref_n);
}

}  // namespace erts::envs::box2d_test
