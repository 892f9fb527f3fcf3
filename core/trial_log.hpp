// What one trial records: named curves of (x, y) points, and the digest over them.
//
// Stable curve names (they become metric arguments and table columns; see docs/manifests.md):
//   eval_return, eval_length   x = env steps at the evaluation point, y = mean over episodes
//   return, length             x = env steps at the end of a training episode
//   true_return                x as `return`: the unshaped return where reward shaping is on
//   tau, signal                x = env steps (DQN) or iteration (GRPO): the temperature and its
//                              driving signal d, logged at evaluation points / per iteration
//   loss                       x = env steps or iteration
// Agents may add more (grpo: group_mean_return, reward_std, mean_abs_adv, approx_kl, ...).
#pragma once
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

namespace erts {

struct Series {
  std::vector<double> x, y;
  void add(double xv, double yv) {
    x.push_back(xv);
    y.push_back(yv);
  }
  bool empty() const { return x.empty(); }
};

class TrialLog {
 public:
  // The named series, created empty on first use. Hold the reference in hot loops.
  Series& series(const std::string& name) { return curves_[name]; }
  const Series* find(const std::string& name) const {
    auto it = curves_.find(name);
    return it == curves_.end() ? nullptr : &it->second;
  }
  const std::map<std::string, Series>& curves() const { return curves_; }
  std::map<std::string, Series>& curves() { return curves_; }

 private:
  std::map<std::string, Series> curves_;
};

// 64-bit FNV-1a over the exact bytes of every number, in a fixed order. A trial's digest is
// this hash of every logged curve (sorted by name, x then y) and the agent's final parameters.
class Digest {
 public:
  void add_bytes(const void* p, std::size_t n) {
    const unsigned char* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) {
      h_ ^= b[i];
      h_ *= 0x100000001b3ULL;
    }
  }
  void add(double v) { add_bytes(&v, sizeof v); }
  void add(std::span<const double> v) { add_bytes(v.data(), v.size_bytes()); }
  void add(std::span<const float> v) { add_bytes(v.data(), v.size_bytes()); }
  void add(const std::string& s) { add_bytes(s.data(), s.size()); }
  std::uint64_t value() const { return h_; }
  std::string hex() const;

 private:
  std::uint64_t h_ = 0xcbf29ce484222325ULL;
};

// Wall-clock curves (`sps`, and any named `wall_...`) measure the machine, not the trial: they
// are stored and plotted but kept out of the digest, so that verify compares what is
// reproducible.
inline bool is_wall_clock_curve(const std::string& name) {
  return name == "sps" || name.rfind("wall_", 0) == 0;
}

// Digest of a log's curves (names, x, y; wall-clock curves excluded) followed by `params` (the
// agent's final parameters).
std::string trial_digest(const TrialLog& log, std::span<const double> params);

// First non-finite value in the log, as "curve[i]" (empty when all are finite).
std::string first_non_finite(const TrialLog& log);

}  // namespace erts
