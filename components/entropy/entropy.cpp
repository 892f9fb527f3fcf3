#include "components/entropy/entropy.hpp"

#include <memory>

#include "core/config_fields.hpp"

namespace erts {

namespace {
using Config = EntropyBonus::Config;
const std::vector<Param<Config>>& params() {
  static const std::vector<Param<Config>> p = {
      param(&Config::coef, "coef",
            "entropy coefficient; default: CleanRL ppo.py ent_coef (its "
            "continuous script's 0 would make this component do nothing)")
          .at_least(0.0)};
  return p;
}
}  // namespace

Config EntropyBonus::Config::from(const ParamSet& p) { return config_of(params(), p); }

void register_entropies(ComponentRegistry& reg) {
  ComponentInfo none;
  none.role = "entropy";
  none.name = "none";
  none.doc = "no entropy bonus";
  reg.add<EntropyBonus>(none, [](const ParamSet&, const BuildContext&) {
    return std::make_unique<EntropyBonus>(EntropyBonus::Kind::none, EntropyBonus::Config{});
  });
  ComponentInfo fixed;
  fixed.role = "entropy";
  fixed.name = "fixed";
  fixed.doc = "entropy bonus with a constant coefficient";
  fixed.schema = schema_of(params());
  reg.add<EntropyBonus>(fixed, [](const ParamSet& p, const BuildContext&) {
    return std::make_unique<EntropyBonus>(EntropyBonus::Kind::fixed, EntropyBonus::Config::from(p));
  });
  ComponentInfo tc;
  tc.role = "entropy";
  tc.name = "tau_coupled";
  tc.doc = "entropy coefficient scaled by the temperature that sampled each action";
  tc.schema = schema_of(params());
  reg.add<EntropyBonus>(tc, [](const ParamSet& p, const BuildContext&) {
    return std::make_unique<EntropyBonus>(EntropyBonus::Kind::tau_coupled,
                                          EntropyBonus::Config::from(p));
  });
}

}  // namespace erts
