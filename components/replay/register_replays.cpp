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
  reg.add<Replay>(UniformReplay::info(), [](const ParamSet& p, const BuildContext& ctx) {
    return std::make_unique<UniformReplay>(UniformReplay::Config::from(p), obs_dim_of(ctx));
  });
  reg.add<Replay>(PrioritizedReplay::info(), [](const ParamSet& p, const BuildContext& ctx) {
    return std::make_unique<PrioritizedReplay>(PrioritizedReplay::Config::from(p),
                                               obs_dim_of(ctx));
  });
}

}  // namespace erts
