// Every torso's registry entry, and a torso's refusal to build a network of the other kind.
#include <memory>
#include <stdexcept>

#include "components/torso/conv_torso.hpp"
#include "components/torso/lstm_torso.hpp"
#include "components/torso/mlp_shared_torso.hpp"
#include "components/torso/mlp_torso.hpp"
#include "components/torso/torsos.hpp"

namespace erts {

std::unique_ptr<FeedForwardNet> Torso::feedforward(const NetRequest&, rng::Generator&) const {
  throw std::logic_error("this torso builds no feed-forward network (the agent's role rules "
                         "should have refused it: it does not provide feedforward)");
}

std::unique_ptr<RecurrentNet> Torso::recurrent(const NetRequest&, rng::Generator&) const {
  throw std::logic_error("this torso builds no recurrent network (the agent's role rules "
                         "should have refused it: it does not provide recurrent)");
}

void register_torsos(ComponentRegistry& reg) {
  reg.add<Torso>(ConvTorso::info(), [](const ParamSet& p, const BuildContext&) {
    return std::make_unique<ConvTorso>(ConvTorso::Config::from(p));
  });
  reg.add<Torso>(MlpTorso::info(), [](const ParamSet& p, const BuildContext&) {
    return std::make_unique<MlpTorso>(MlpTorso::Config::from(p));
  });
  reg.add<Torso>(LstmTorso::info(), [](const ParamSet& p, const BuildContext&) {
    return std::make_unique<LstmTorso>(LstmTorso::Config::from(p));
  });
  reg.add<Torso>(MlpSharedTorso::info(), [](const ParamSet& p, const BuildContext&) {
    return std::make_unique<MlpSharedTorso>(MlpSharedTorso::Config::from(p));
  });
}

}  // namespace erts
