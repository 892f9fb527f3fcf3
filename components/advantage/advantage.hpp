// The `advantage` role: advantages and value targets of a rollout (T steps x N envs, index
// t * N + e, as ppo stores it).
//
//   gae          delta_t = r_t + gamma V(s_{t+1}) (1 - done_t) - V(s_t)
//                A_t = delta_t + gamma lambda (1 - done_t) A_{t+1}      (Schulman et al. 2016)
//   monte_carlo  the discounted return minus the critic's value (the paper's "No GAE"): it
//                bootstraps from the critic where the rollout cuts an episode (V of the
//                observation after the last step) and at time-limit truncations, so it is GAE
//                with lambda = 1 exactly (tests/components/ppo_test.cpp checks it).
// done_t: the episode ended after step t (terminated, or truncated: a truncation's reward
// already carries gamma V(final observation), ppo.hpp). Returns R_t = A_t + V(s_t).
#pragma once
#include <cstdint>
#include <span>

#include "components/registry.hpp"

namespace erts {

struct RolloutView {
  int steps = 0, envs = 0;
  std::span<const float> rewards, values;   // T * N
  std::span<const std::uint8_t> done;       // T * N
  std::span<const float> last_values;       // N: V of each env's observation after step T-1
};

class Advantage {
 public:
  virtual ~Advantage() = default;
  virtual double gamma() const = 0;
  virtual double lambda() const = 0;
  // Writes advantages and returns (T * N each). Accumulates in double.
  void compute(const RolloutView& r, std::span<float> adv, std::span<float> ret) const;
};

class GaeAdvantage final : public Advantage {
 public:
  struct Config {
    double gamma = 0.99;   // CleanRL ppo_continuous_action.py
    double lambda = 0.95;  // CleanRL gae_lambda
    bool operator==(const Config&) const = default;
    static Config from(const ParamSet& p);
  };
  static ComponentInfo info();
  explicit GaeAdvantage(const Config& c) : c_(c) {}
  double gamma() const override { return c_.gamma; }
  double lambda() const override { return c_.lambda; }

 private:
  Config c_;
};

class MonteCarloAdvantage final : public Advantage {
 public:
  struct Config {
    double gamma = 0.99;
    bool operator==(const Config&) const = default;
    static Config from(const ParamSet& p);
  };
  static ComponentInfo info();
  explicit MonteCarloAdvantage(const Config& c) : c_(c) {}
  double gamma() const override { return c_.gamma; }
  double lambda() const override { return 1.0; }

 private:
  Config c_;
};

void register_advantages(ComponentRegistry& reg);

template <>
struct RoleOf<Advantage> {
  static constexpr std::string_view name = "advantage";
};

}  // namespace erts
