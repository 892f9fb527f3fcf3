// What the annealing schedules share (linear_anneal, exponential_anneal): tau moves from
// tau_start to tau_end with the schedule progress the agent sets, clamped to [0, 1], along the
// schedule's shape at(p); tau is its whole state. The progress clock is the agent's (dqn:
// (t - learning_starts) / budget, linear_anneal.hpp says why).
#pragma once
#include <algorithm>
#include <span>
#include <vector>

#include "components/registry.hpp"
#include "components/temperature/temperature.hpp"

namespace erts {

class AnnealTemperature : public Temperature {
 public:
  struct Config {
    double tau_start = 2.0;  // > 0; Table 1's anneal start
    double tau_end = 0.1;    // > 0; Table 1's anneal end
    bool operator==(const Config&) const = default;
    static Config from(const ParamSet& p);
  };
  // The keys tau_start and tau_end, each schedule's schema.
  static Schema schema();

  explicit AnnealTemperature(const Config& c) : c_(c), tau_(c.tau_start) {}
  double tau() const override { return tau_; }
  bool checkpointable() const override { return true; }
  std::vector<double> state() const override { return {tau_}; }
  void set_state(std::span<const double> s) override { tau_ = s[0]; }
  // progress outside [0, 1] is clamped.
  void set_progress(double progress) override { tau_ = at(std::clamp(progress, 0.0, 1.0)); }

 protected:
  // tau at progress p in [0, 1]: tau_start at 0, tau_end at 1.
  virtual double at(double p) const = 0;
  Config c_;

 private:
  double tau_;
};

}  // namespace erts
