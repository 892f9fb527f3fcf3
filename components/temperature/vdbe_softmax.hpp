// `vdbe_softmax`: the paper's VDBE-Softmax variant (Tables 1-2), not Tokic's epsilon mixture.
// A "confidence in exploring" u in [0, 1] follows the error signal d (dqn: the batch's mean
// |TD error| of each update):
//     u <- (1 - delta) u + delta (1 - exp(-d / sigma)),   u(0) = u0,
//     tau = tau_min + (tau_max - tau_min) u.
// (Tokic 2010 uses the same recursion with f = (1 - e^{-d/sigma}) / (1 + e^{-d/sigma}) and
// epsilon in place of u; the paper's variant swaps in 1 - e^{-d/sigma} and a temperature.)
#pragma once
#include "components/registry.hpp"
#include "components/temperature/temperature.hpp"

namespace erts {

class VdbeSoftmaxTemperature final : public Temperature {
 public:
  struct Config {
    double tau_min = 0.1;  // Table 1's range
    double tau_max = 2.0;
    double sigma = 1.0;    // > 0, inverse sensitivity (Tokic 2010's sigma = 1 in the paper)
    double delta = 0.0;    // in [0, 1]; 0 = auto: 1 / |A| (Tokic 2010)
    double u0 = 1.0;       // initial u: start at tau_max (fully exploring)
    bool operator==(const Config&) const = default;
    static Config from(const ParamSet& p);
  };
  static ComponentInfo info();

  // n_actions resolves delta = 0 (auto) to 1 / n_actions.
  VdbeSoftmaxTemperature(const Config& c, int n_actions);

  double tau() const override { return c_.tau_min + (c_.tau_max - c_.tau_min) * u_; }
  double signal() const override { return d_; }
  std::optional<Signal> driven_by() const override { return Signal::td_error; }
  using Temperature::observe;
  void observe(double d) override;
  bool checkpointable() const override { return true; }
  std::vector<double> state() const override { return {delta_, u_, d_}; }
  void set_state(std::span<const double> s) override {
    delta_ = s[0];
    u_ = s[1];
    d_ = s[2];
  }

  double delta() const { return delta_; }
  double u() const { return u_; }

 private:
  Config c_;
  double delta_;
  double u_;
  double d_;
};

}  // namespace erts
