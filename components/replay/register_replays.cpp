// The replay family's registrations (called from components/register_all.cpp).
#include <memory>
#include <stdexcept>

#include "components/replay/prioritized.hpp"
#include "components/replay/replays.hpp"
#include "components/replay/uniform.hpp"

namespace erts {

namespace {
int obs_dim_of(const BuildContext& ctx) {
  if (ctx.obs_dim <= 0) throw std::logic_error("replay: BuildContext.obs_dim is not set");
  return ctx.obs_dim;
}
}  // namespace

void register_replays(ComponentRegistry& reg) {
  // `none`: an on-policy agent's minibatches come from the current rollout alone (ppo). A
  // description only: no buffer is built (dqn, which needs one, rejects it by its role_types).
  ComponentInfo none;
  none.role = "replay";
  none.name = "none";
  none.doc = "no replay: on-policy minibatches shuffled from the current rollout (ppo)";
  reg.add<Replay>(none, [](const ParamSet&, const BuildContext&) -> std::unique_ptr<Replay> {
    throw std::logic_error("replay none builds no buffer (ppo reads it as a description)");
  });
  reg.add<Replay>(UniformReplay::info(), [](const ParamSet& p, const BuildContext& ctx) {
    return std::make_unique<UniformReplay>(UniformReplay::Config::from(p), obs_dim_of(ctx));
  });
  reg.add<Replay>(PrioritizedReplay::info(), [](const ParamSet& p, const BuildContext& ctx) {
    return std::make_unique<PrioritizedReplay>(PrioritizedReplay::Config::from(p),
                                               obs_dim_of(ctx));
  });
}

}  // namespace erts
