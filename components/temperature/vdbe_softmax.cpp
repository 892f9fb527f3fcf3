#include "components/temperature/vdbe_softmax.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "components/temperature/tau_range.hpp"

namespace erts {

namespace {
using Config = VdbeSoftmaxTemperature::Config;
const std::vector<Param<Config>>& params() {
  static const std::vector<Param<Config>> p = {
      tau_min_param(&Config::tau_min), tau_max_param(&Config::tau_max),
      param(&Config::sigma, "sigma",
            "error scale of 1 - exp(-d/sigma); default 1.0 (paper, as "
            "Tokic 2010)")
          .above(0.0),
      param(&Config::delta, "delta", "mixing rate per update; 0 = auto: 1/|A| (Tokic 2010)")
          .at_least(0.0)
          .at_most(1.0),
      param(&Config::u0, "u0",
            "initial u; default 1: start at tau_max (Tokic 2010's "
            "epsilon(0) = 1)")
          .at_least(0.0)
          .at_most(1.0)};
  return p;
}
}  // namespace

Config VdbeSoftmaxTemperature::Config::from(const ParamSet& p) { return config_of(params(), p); }

VdbeSoftmaxTemperature::VdbeSoftmaxTemperature(const Config& c, int n_actions)
    : c_(c), u_(c.u0), d_(std::numeric_limits<double>::quiet_NaN()) {
  if (c.delta > 0.0) {
    delta_ = c.delta;
  } else {
    if (n_actions <= 0)
      throw std::logic_error("vdbe_softmax: delta = auto (1/|A|) needs a discrete action space");
    delta_ = 1.0 / n_actions;
  }
}

void VdbeSoftmaxTemperature::observe(double d) {
  d_ = d;
  u_ = (1.0 - delta_) * u_ + delta_ * (1.0 - std::exp(-d / c_.sigma));
}

ComponentInfo VdbeSoftmaxTemperature::info() {
  ComponentInfo i;
  i.role = "temperature";
  i.name = "vdbe_softmax";
  i.doc = "the paper's VDBE-Softmax: u <- (1-delta) u + delta (1 - exp(-d/sigma)), "
          "tau = tau_min + (tau_max - tau_min) u";
  i.schema = schema_of(params());
  i.needs = [](const ParamSet&) {
    return std::vector<std::string>{std::string(signal_name(Signal::td_error))};
  };
  i.check = [](const ParamSet& p) { check_tau_range(p, "temperature vdbe_softmax"); };
  return i;
}

}  // namespace erts
