#include "components/temperature/erts.hpp"

#include <limits>

#include "components/temperature/tau_range.hpp"

namespace erts {

namespace {
using Config = ErtsTemperature::Config;

// The aliases' keys leave out `signal`: their factory sets the signal they fix.
std::vector<Param<Config>> erts_params(bool with_signal) {
  std::vector<Param<Config>> p = {tau_min_param(&Config::tau_min), tau_max_param(&Config::tau_max),
                                  param(&Config::kappa, "kappa",
                                        "signal scale at which tau is mid-range (Eq. 1); the paper "
                                        "tunes it per env (0.5..50), gives no default")
                                      .above(0.0),
                                  param(&Config::window, "window",
                                        "W: signals averaged into d (paper Sec. 3.1, which gives "
                                        "no W; 100: erts's choice)")
                                      .at_least(1)};
  if (with_signal) {
    std::vector<std::pair<std::string, Signal>> names;
    for (std::size_t k = 0; k < kSignalNames.size(); ++k)
      names.emplace_back(kSignalNames[k], static_cast<Signal>(k));
    p.push_back(choice(&Config::signal, "signal", names,
                       "the error signal d; the agent must provide it (erts list "
                       "components: each agent's provides)"));
  }
  return p;
}
const std::vector<Param<Config>>& params(bool with_signal) {
  static const std::vector<Param<Config>> with = erts_params(true), without = erts_params(false);
  return with_signal ? with : without;
}
}  // namespace

Config ErtsTemperature::Config::from(const ParamSet& p) {
  return config_of(params(p.has("signal")), p);
}

ErtsTemperature::ErtsTemperature(const Config& c)
    : c_(c),
      ring_(static_cast<std::size_t>(c.window), 0.0),
      d_(std::numeric_limits<double>::quiet_NaN()),
      tau_(c.tau_max) {}

void ErtsTemperature::observe(double d) {
  ring_[next_] = d;
  next_ = (next_ + 1) % ring_.size();
  if (count_ < ring_.size()) ++count_;
  // The exact mean, summed afresh in a fixed order (no running-sum drift); W is small.
  double sum = 0.0;
  for (std::size_t i = 0; i < count_; ++i) sum += ring_[i];
  d_ = sum / static_cast<double>(count_);
  tau_ = eq1(d_, c_.kappa, c_.tau_min, c_.tau_max);
}

ComponentInfo ErtsTemperature::info() {
  ComponentInfo i;
  i.role = "temperature";
  i.name = "erts";
  i.doc = "ERTS (Eq. 1): tau = tau_min + (tau_max - tau_min) d / (d + kappa), d the mean of "
          "the last `window` signals";
  i.schema = schema_of(params(true));
  i.needs = [](const ParamSet& p) { return std::vector<std::string>{p.get_string("signal")}; };
  i.check = [](const ParamSet& p) { check_tau_range(p, "temperature erts"); };
  return i;
}

ComponentInfo ErtsTemperature::alias_info(const std::string& name, const std::string& signal) {
  ComponentInfo i;
  i.role = "temperature";
  i.name = name;
  i.doc = "erts with signal " + signal + " (paper Sec. 3.2)";
  i.schema = schema_of(params(false));
  i.needs = [signal](const ParamSet&) { return std::vector<std::string>{signal}; };
  i.alias_of = "erts";
  i.check = [name](const ParamSet& p) { check_tau_range(p, "temperature " + name); };
  return i;
}

}  // namespace erts
