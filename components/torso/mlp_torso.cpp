#include "components/torso/mlp_torso.hpp"

#include <memory>

#include "core/spec_builders.hpp"

namespace erts {

MlpTorso::Config MlpTorso::Config::from(const ParamSet& p) {
  Config c;
  c.width = static_cast<int>(p.get_int("width"));
  c.depth = static_cast<int>(p.get_int("depth"));
  c.activation = nn::activation_from_name(p.get_string("activation"));
  return c;
}

nn::MLPConfig MlpTorso::network(int in, int out) const {
  nn::MLPConfig m;
  m.in = in;
  m.out = out;
  m.width = config.width;
  m.depth = config.depth;
  m.activation = config.activation;
  // Orthogonal init with gain sqrt(2) on hidden layers and 1 on the head: CleanRL's
  // layer_init (nn::MLPConfig's defaults).
  return m;
}

ComponentInfo MlpTorso::info() {
  ComponentInfo i;
  i.role = "torso";
  i.name = "mlp";
  i.doc = "fully connected torso: depth layers of width units (orthogonal init, CleanRL)";
  i.schema = {spec::integer("width", "64", "units per hidden layer; default: SB3 net_arch [64, 64]")
                  .at_least(1),
              spec::integer("depth", "2", "hidden layers; default: SB3 net_arch [64, 64]")
                  .at_least(0),
              spec::choice("activation", "relu", {"relu", "tanh"},
                           "hidden activation; default relu (SB3 DQN, CleanRL dqn.py)")};
  return i;
}

void register_torsos(ComponentRegistry& reg) {
  reg.add<MlpTorso>(MlpTorso::info(), [](const ParamSet& p, const BuildContext&) {
    return std::make_unique<MlpTorso>(MlpTorso{MlpTorso::Config::from(p)});
  });
}

}  // namespace erts
