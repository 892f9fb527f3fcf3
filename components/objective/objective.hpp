// The `objective` role: the policy loss an on-policy agent (ppo) minimises, per sample, with
// its derivative in log pi(a|s), and how the value loss is clipped.
//
//   ppo_clip    L = -min(r A, clip(r, 1 - eps, 1 + eps) A),  r = exp(logp - logp_old)
//               (Schulman et al. 2017, Eq. 7); optional value-loss clipping (CleanRL's
//               clip_vloss, the baselines ppo2 form).
//   vanilla_pg  L = -logp A: the plain policy gradient, no ratio, no clipping (the paper's
//               "No PPO"); one epoch per rollout by default, its own `epochs` so that a study
//               can tell "no clipping" from "fewer gradient steps".
#pragma once
#include <algorithm>
#include <cmath>
#include <optional>

#include "components/registry.hpp"

namespace erts {

class Objective {
 public:
  virtual ~Objective() = default;
  // Per-sample policy loss for log pi(a|s) = logp under the current policy, logp_old under
  // the policy that acted, and advantage adv; writes dL/dlogp.
  virtual double loss(double logp, double logp_old, double adv, double* dloss_dlogp) const = 0;
  // Epochs per rollout if the objective fixes them (vanilla_pg), else the agent's.
  virtual std::optional<int> epochs() const { return std::nullopt; }
  // Value-loss clipping range around the old value (none: unclipped 0.5 (V - R)^2).
  virtual std::optional<double> value_clip() const { return std::nullopt; }
  // The clip range used for the logged clip fraction (0: no clipping).
  virtual double clip() const { return 0.0; }
};

class PpoClipObjective final : public Objective {
 public:
  struct Config {
    double clip = 0.2;        // CleanRL ppo_continuous_action.py clip_coef
    bool clip_value = true;   // CleanRL clip_vloss
    bool operator==(const Config&) const = default;
    static Config from(const ParamSet& p);
  };
  static ComponentInfo info();
  explicit PpoClipObjective(const Config& c) : c_(c) {}
  double loss(double logp, double logp_old, double adv, double* g) const override {
    const double r = std::exp(logp - logp_old);
    const double unclipped = -adv * r;
    const double clipped = -adv * std::clamp(r, 1.0 - c_.clip, 1.0 + c_.clip);
    if (unclipped >= clipped) {  // max of the two losses = min of the two objectives
      if (g) *g = -adv * r;
      return unclipped;
    }
    if (g) *g = 0.0;  // the clipped term is flat in logp
    return clipped;
  }
  std::optional<double> value_clip() const override {
    return c_.clip_value ? std::optional<double>(c_.clip) : std::nullopt;
  }
  double clip() const override { return c_.clip; }

 private:
  Config c_;
};

class VanillaPgObjective final : public Objective {
 public:
  struct Config {
    int epochs = 1;  // one pass over each rollout: the plain policy gradient (REINFORCE/A2C)
    bool operator==(const Config&) const = default;
    static Config from(const ParamSet& p);
  };
  static ComponentInfo info();
  explicit VanillaPgObjective(const Config& c) : c_(c) {}
  double loss(double logp, double, double adv, double* g) const override {
    if (g) *g = -adv;
    return -logp * adv;
  }
  std::optional<int> epochs() const override { return c_.epochs; }

 private:
  Config c_;
};

// 0.5 (V - R)^2, or with clipping c around V_old: 0.5 max((V - R)^2, (V_c - R)^2),
// V_c = V_old + clamp(V - V_old, -c, c). Writes dL/dV.
inline double value_loss(double v, double v_old, double ret, std::optional<double> clip,
                         double* dloss_dv) {
  const double d = v - ret;
  if (!clip) {
    if (dloss_dv) *dloss_dv = d;
    return 0.5 * d * d;
  }
  const double dv = std::clamp(v - v_old, -*clip, *clip);
  const double dc = v_old + dv - ret;
  if (d * d >= dc * dc) {
    if (dloss_dv) *dloss_dv = d;
    return 0.5 * d * d;
  }
  // V_c moves with V only inside the clip range.
  const bool inside = std::abs(v - v_old) < *clip;
  if (dloss_dv) *dloss_dv = inside ? dc : 0.0;
  return 0.5 * dc * dc;
}

void register_objectives(ComponentRegistry& reg);

template <>
struct RoleOf<Objective> {
  static constexpr std::string_view name = "objective";
};

}  // namespace erts
