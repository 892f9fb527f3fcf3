#include "components/temperature/vdbe_softmax.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/spec_builders.hpp"
#include "components/temperature/tau_range.hpp"

namespace erts {

VdbeSoftmaxTemperature::Config VdbeSoftmaxTemperature::Config::from(const ParamSet& p) {
  return {.tau_min = p.get_double("tau_min"),
          .tau_max = p.get_double("tau_max"),
          .sigma = p.get_double("sigma"),
          .delta = p.get_double("delta"),
          .u0 = p.get_double("u0")};
}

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
  i.schema = {tau_min_spec(), tau_max_spec(),
              spec::real("sigma", "1.0", "error scale of 1 - exp(-d/sigma); default 1.0 (paper, "
                                         "as Tokic 2010)")
                  .above(0.0),
              spec::real("delta", "0", "mixing rate per update; 0 = auto: 1/|A| (Tokic 2010)")
                  .at_least(0.0)
                  .at_most(1.0),
              spec::real("u0", "1.0", "initial u; default 1: start at tau_max (Tokic 2010's "
                                      "epsilon(0) = 1)")
                  .at_least(0.0)
                  .at_most(1.0)};
  i.needs = [](const ParamSet&) {
    return std::vector<std::string>{std::string(signal_name(Signal::td_error))};
  };
  i.check = [](const ParamSet& p) { check_tau_range(p, "temperature vdbe_softmax"); };
  return i;
}

}  // namespace erts
