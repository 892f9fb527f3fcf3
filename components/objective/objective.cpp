#include "components/objective/objective.hpp"

#include <memory>

#include "core/config_fields.hpp"

namespace erts {

namespace {
const std::vector<Param<PpoClipObjective::Config>>& ppo_clip_objective_params() {
  static const std::vector<Param<PpoClipObjective::Config>> p = {
      param(&PpoClipObjective::Config::clip, "clip",
            "ratio clip epsilon; default: CleanRL clip_coef")
          .above(0.0)
          .at_most(1.0),
      param(&PpoClipObjective::Config::clip_value, "clip_value",
            "clip the value loss around the old value with the same epsilon; default: "
            "CleanRL clip_vloss"),
  };
  return p;
}
}  // namespace

PpoClipObjective::Config PpoClipObjective::Config::from(const ParamSet& p) {
  return config_of(ppo_clip_objective_params(), p);
}

ComponentInfo PpoClipObjective::info() {
  ComponentInfo i;
  i.role = "objective";
  i.name = "ppo_clip";
  i.doc = "PPO's clipped surrogate -min(r A, clip(r) A) (Schulman et al. 2017), optional "
          "value-loss clipping";
  i.schema = schema_of(ppo_clip_objective_params());
  return i;
}

namespace {
const std::vector<Param<VanillaPgObjective::Config>>& vanilla_pg_objective_params() {
  static const std::vector<Param<VanillaPgObjective::Config>> p = {
      param(&VanillaPgObjective::Config::epochs, "epochs",
            "passes over each rollout (1: the plain on-policy gradient); set it "
            "to the agent's update_epochs to isolate the clipping")
          .at_least(1)};
  return p;
}
}  // namespace

VanillaPgObjective::Config VanillaPgObjective::Config::from(const ParamSet& p) {
  return config_of(vanilla_pg_objective_params(), p);
}

ComponentInfo VanillaPgObjective::info() {
  ComponentInfo i;
  i.role = "objective";
  i.name = "vanilla_pg";
  i.doc = "plain policy gradient -log pi(a|s) A, no ratio, no clipping (the paper's \"No PPO\")";
  i.schema = schema_of(vanilla_pg_objective_params());
  return i;
}

void register_objectives(ComponentRegistry& reg) {
  reg.add<Objective>(PpoClipObjective::info(), [](const ParamSet& p, const BuildContext&) {
    return std::make_unique<PpoClipObjective>(PpoClipObjective::Config::from(p));
  });
  reg.add<Objective>(VanillaPgObjective::info(), [](const ParamSet& p, const BuildContext&) {
    return std::make_unique<VanillaPgObjective>(VanillaPgObjective::Config::from(p));
  });
}

}  // namespace erts
