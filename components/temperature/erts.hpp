// `erts` (Error-Rate Temperature Steering), paper Eq. 1:
//     tau = tau_min + (tau_max - tau_min) * d / (d + kappa),
// with d the mean of the last `window` observed signals (W in the paper) and kappa > 0 the
// signal scale at which tau sits at the middle of its range. tau = tau_max until the first
// observation (an agent that has not learned anything yet explores fully).
//
// The signal is a parameter: any name of components/temperature/signals.hpp that the trial's
// agent provides (the paper's: dqn's td_error, Sec. 3.1; grpo's reward_std and
// mean_abs_advantage, Sec. 3.2). The aliases erts_variance (reward_std) and erts_advantage
// (mean_abs_advantage) are registered as this class with the signal fixed (their schema has
// no `signal` key).
#pragma once
#include <string>
#include <vector>

#include "components/registry.hpp"
#include "components/temperature/temperature.hpp"

namespace erts {

class ErtsTemperature final : public Temperature {
 public:
  struct Config {
    double tau_min = 0.1;  // Table 1's range
    double tau_max = 2.0;
    double kappa = 1.0;    // > 0; the paper sweeps it per env (0.5, 2.0 on CartPole; 1, 5 on
                           // MountainCar; 50 and 0.5 for GRPO): no paper-wide default
    int window = 100;      // W: number of recent signals averaged (the paper gives
                           // no W; 100 is erts's choice)
    Signal signal = Signal::td_error;  // a name of signals.hpp
    bool operator==(const Config&) const = default;
    static Config from(const ParamSet& p);
  };
  // The registry entry of `erts` (signal a parameter) and of its aliases (signal fixed).
  static ComponentInfo info();
  static ComponentInfo alias_info(const std::string& name, const std::string& signal);

  explicit ErtsTemperature(const Config& c);

  double tau() const override { return tau_; }
  double signal() const override { return d_; }  // the window mean d (NaN before any)
  std::optional<Signal> driven_by() const override { return c_.signal; }
  using Temperature::observe;
  void observe(double d) override;
  bool checkpointable() const override { return true; }
  std::vector<double> state() const override {
    std::vector<double> s = ring_;
    s.push_back(static_cast<double>(next_));
    s.push_back(static_cast<double>(count_));
    s.push_back(d_);
    s.push_back(tau_);
    return s;
  }
  void set_state(std::span<const double> s) override {
    ring_.assign(s.begin(), s.end() - 4);
    next_ = static_cast<std::size_t>(s[s.size() - 4]);
    count_ = static_cast<std::size_t>(s[s.size() - 3]);
    d_ = s[s.size() - 2];
    tau_ = s[s.size() - 1];
  }

  const Config& config() const { return c_; }
  // Eq. 1 for a given window mean d >= 0.
  static double eq1(double d, double kappa, double tau_min, double tau_max) {
    return tau_min + (tau_max - tau_min) * d / (d + kappa);
  }

 private:
  Config c_;
  std::vector<double> ring_;  // the last `window` signals, ring_[next_] is the oldest once full
  std::size_t next_ = 0, count_ = 0;
  double d_;
  double tau_;
};

}  // namespace erts
