#include "components/objective/objective.hpp"

#include <memory>

#include "core/spec_builders.hpp"

namespace erts {

PpoClipObjective::Config PpoClipObjective::Config::from(const ParamSet& p) {
  return {.clip = p.get_double("clip"), .clip_value = p.get_bool("clip_value")};
}

ComponentInfo PpoClipObjective::info() {
  ComponentInfo i;
  i.role = "objective";
  i.name = "ppo_clip";
  i.doc = "PPO's clipped surrogate -min(r A, clip(r) A) (Schulman et al. 2017), optional "
          "value-loss clipping";
  i.schema = {
      spec::real("clip", "0.2", "ratio clip epsilon; default: CleanRL clip_coef").above(0.0).at_most(1.0),
      spec::boolean("clip_value", "true",
                    "clip the value loss around the old value with the same epsilon; default: "
                    "CleanRL clip_vloss"),
  };
  return i;
}

VanillaPgObjective::Config VanillaPgObjective::Config::from(const ParamSet& p) {
  return {.epochs = static_cast<int>(p.get_int("epochs"))};
}

ComponentInfo VanillaPgObjective::info() {
  ComponentInfo i;
  i.role = "objective";
  i.name = "vanilla_pg";
  i.doc = "plain policy gradient -log pi(a|s) A, no ratio, no clipping (the paper's \"No PPO\")";
  i.schema = {spec::integer("epochs", "1",
                            "passes over each rollout (1: the plain on-policy gradient); set it "
                            "to the agent's update_epochs to isolate the clipping")
                  .at_least(1)};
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
