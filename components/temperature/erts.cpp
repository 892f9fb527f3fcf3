#include "components/temperature/erts.hpp"

#include <limits>

#include "core/spec_builders.hpp"
#include "components/temperature/tau_range.hpp"

namespace erts {

namespace {
const std::vector<std::string> kSignals(kSignalNames.begin(), kSignalNames.end());

Schema erts_schema(bool with_signal) {
  Schema s = {tau_min_spec(), tau_max_spec(),
              spec::real("kappa", "1.0", "signal scale at which tau is mid-range (Eq. 1); the "
                                         "paper tunes it per env (0.5..50), gives no default")
                  .above(0.0),
              spec::integer("window", "100", "W: signals averaged into d (paper Sec. 3.1, which "
                                             "gives no W; 100: erts's choice)")
                  .at_least(1)};
  if (with_signal)
    s.push_back(spec::choice("signal", "td_error", kSignals,
                             "the error signal d: td_error (dqn), reward_std or "
                             "mean_abs_advantage (grpo)"));
  return s;
}
}  // namespace

ErtsTemperature::Config ErtsTemperature::Config::from(const ParamSet& p) {
  Config c;
  c.tau_min = p.get_double("tau_min");
  c.tau_max = p.get_double("tau_max");
  c.kappa = p.get_double("kappa");
  c.window = static_cast<int>(p.get_int("window"));
  // The aliases have no `signal` key: their factory sets the signal they fix.
  if (p.has("signal")) c.signal = parse_signal(p.get_string("signal"));
  return c;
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
  i.schema = erts_schema(true);
  i.needs = [](const ParamSet& p) { return std::vector<std::string>{p.get_string("signal")}; };
  i.check = [](const ParamSet& p) { check_tau_range(p, "temperature erts"); };
  return i;
}

ComponentInfo ErtsTemperature::alias_info(const std::string& name, const std::string& signal) {
  ComponentInfo i;
  i.role = "temperature";
  i.name = name;
  i.doc = "erts with signal " + signal + " (paper Sec. 3.2)";
  i.schema = erts_schema(false);
  i.needs = [signal](const ParamSet&) { return std::vector<std::string>{signal}; };
  i.alias_of = "erts";
  i.check = [name](const ParamSet& p) { check_tau_range(p, "temperature " + name); };
  return i;
}

}  // namespace erts
