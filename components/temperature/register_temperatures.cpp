// The temperature family's registrations (called from components/register_all.cpp).
#include <memory>

#include "components/temperature/erts.hpp"
#include "components/temperature/erts_per_state.hpp"
#include "components/temperature/exponential_anneal.hpp"
#include "components/temperature/fixed.hpp"
#include "components/temperature/linear_anneal.hpp"
#include "components/temperature/temperatures.hpp"
#include "components/temperature/vdbe_softmax.hpp"

namespace erts {

void register_temperatures(ComponentRegistry& reg) {
  reg.add<Temperature>(FixedTemperature::info(), [](const ParamSet& p, const BuildContext&) {
    return std::make_unique<FixedTemperature>(FixedTemperature::Config::from(p));
  });
  reg.add<Temperature>(LinearAnnealTemperature::info(),
                       [](const ParamSet& p, const BuildContext&) {
                         return std::make_unique<LinearAnnealTemperature>(
                             LinearAnnealTemperature::Config::from(p));
                       });
  reg.add<Temperature>(ExponentialAnnealTemperature::info(),
                       [](const ParamSet& p, const BuildContext&) {
                         return std::make_unique<ExponentialAnnealTemperature>(
                             ExponentialAnnealTemperature::Config::from(p));
                       });
  reg.add<Temperature>(VdbeSoftmaxTemperature::info(),
                       [](const ParamSet& p, const BuildContext& ctx) {
                         return std::make_unique<VdbeSoftmaxTemperature>(
                             VdbeSoftmaxTemperature::Config::from(p), ctx.n_actions);
                       });
  reg.add<Temperature>(ErtsTemperature::info(), [](const ParamSet& p, const BuildContext&) {
    return std::make_unique<ErtsTemperature>(ErtsTemperature::Config::from(p));
  });
  reg.add<Temperature>(ErtsPerStateTemperature::info(), make_erts_per_state);
  // Aliases: the same class with the signal fixed.
  for (const auto& [name, signal] : {std::pair<const char*, const char*>{"erts_variance", "reward_std"},
                                     {"erts_advantage", "mean_abs_advantage"}}) {
    std::string sig = signal;
    reg.add<Temperature>(ErtsTemperature::alias_info(name, sig),
                         [sig](const ParamSet& p, const BuildContext&) {
                           auto c = ErtsTemperature::Config::from(p);
                           c.signal = parse_signal(sig);
                           return std::make_unique<ErtsTemperature>(c);
                         });
  }
}

}  // namespace erts
