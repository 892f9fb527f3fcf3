// The `entropy` role: the coefficient of the entropy bonus, per sample.
//   none         0
//   fixed        c
//   tau_coupled  c * tau, with tau the temperature that sampled the action (per state when
//                the temperature is per state): exploration pressure rises where tau does
//                (the paper's Sec. 6 stack).
// The loss carries -coef * H(pi(.|s)).
#pragma once
#include "components/registry.hpp"

namespace erts {

class EntropyBonus {
 public:
  struct Config {
    double coef = 0.01;  // CleanRL ppo.py (discrete) ent_coef; ppo_continuous_action.py uses 0
    bool operator==(const Config&) const = default;
    static Config from(const ParamSet& p);
  };
  enum class Kind { none, fixed, tau_coupled };
  EntropyBonus(Kind k, const Config& c) : kind_(k), c_(c) {}
  double coef(double tau) const {
    switch (kind_) {
      case Kind::none: return 0.0;
      case Kind::fixed: return c_.coef;
      case Kind::tau_coupled: return c_.coef * tau;
    }
    return 0.0;
  }
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
  Config c_;
};

void register_entropies(ComponentRegistry& reg);

template <>
struct RoleOf<EntropyBonus> {
  static constexpr std::string_view name = "entropy";
};

}  // namespace erts
