#include "components/advantage/advantage.hpp"

#include <memory>
#include <stdexcept>

#include "core/config_fields.hpp"

namespace erts {

void Advantage::compute(const RolloutView& r, std::span<float> adv, std::span<float> ret) const {
  const auto T = static_cast<std::size_t>(r.steps), N = static_cast<std::size_t>(r.envs);
  if (r.rewards.size() != T * N || r.values.size() != T * N || r.done.size() != T * N ||
      r.last_values.size() != N || adv.size() != T * N || ret.size() != T * N)
    throw std::invalid_argument("Advantage::compute: spans must hold steps x envs entries");
  const double g = gamma(), gl = gamma() * lambda();
  for (std::size_t e = 0; e < N; ++e) {
    double a_next = 0;
    double v_next = r.last_values[e];
    for (std::size_t t = T; t-- > 0;) {
      const std::size_t i = t * N + e;
      const double live = r.done[i] ? 0.0 : 1.0;
      const double v = r.values[i];
      const double delta = static_cast<double>(r.rewards[i]) + g * v_next * live - v;
      const double a = delta + gl * live * a_next;
      adv[i] = static_cast<float>(a);
      ret[i] = static_cast<float>(a + v);
      a_next = a;
      v_next = v;
    }
  }
}

namespace {
const std::vector<Param<GaeAdvantage::Config>>& gae_advantage_params() {
  static const std::vector<Param<GaeAdvantage::Config>> p = {
      param(&GaeAdvantage::Config::gamma, "gamma",
            "discount; default: CleanRL ppo_continuous_action.py")
          .at_least(0.0)
          .at_most(1.0),
      param(&GaeAdvantage::Config::lambda, "lambda", "GAE lambda; default: CleanRL gae_lambda")
          .at_least(0.0)
          .at_most(1.0),
  };
  return p;
}
}  // namespace

GaeAdvantage::Config GaeAdvantage::Config::from(const ParamSet& p) {
  return config_of(gae_advantage_params(), p);
}

ComponentInfo GaeAdvantage::info() {
  ComponentInfo i;
  i.role = "advantage";
  i.name = "gae";
  i.discount = ComponentInfo::Discount{.key = "gamma"};
  i.doc = "generalized advantage estimation (Schulman et al. 2016)";
  i.schema = schema_of(gae_advantage_params());
  return i;
}

namespace {
const std::vector<Param<MonteCarloAdvantage::Config>>& monte_carlo_advantage_params() {
  static const std::vector<Param<MonteCarloAdvantage::Config>> p = {
      param(&MonteCarloAdvantage::Config::gamma, "gamma", "discount; default: CleanRL")
          .at_least(0.0)
          .at_most(1.0)};
  return p;
}
}  // namespace

MonteCarloAdvantage::Config MonteCarloAdvantage::Config::from(const ParamSet& p) {
  return config_of(monte_carlo_advantage_params(), p);
}

ComponentInfo MonteCarloAdvantage::info() {
  ComponentInfo i;
  i.role = "advantage";
  i.name = "monte_carlo";
  i.discount = ComponentInfo::Discount{.key = "gamma"};
  i.doc = "discounted return minus V(s), bootstrapped at rollout cuts and truncations "
          "(= GAE with lambda 1; the paper's \"No GAE\")";
  i.schema = schema_of(monte_carlo_advantage_params());
  return i;
}

void register_advantages(ComponentRegistry& reg) {
  reg.add<Advantage>(GaeAdvantage::info(), [](const ParamSet& p, const BuildContext&) {
    return std::make_unique<GaeAdvantage>(GaeAdvantage::Config::from(p));
  });
  reg.add<Advantage>(MonteCarloAdvantage::info(), [](const ParamSet& p, const BuildContext&) {
    return std::make_unique<MonteCarloAdvantage>(MonteCarloAdvantage::Config::from(p));
  });
}

}  // namespace erts
