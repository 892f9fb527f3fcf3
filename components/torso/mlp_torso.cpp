#include "components/torso/mlp_torso.hpp"

#include <memory>

#include "components/torso/lstm_torso.hpp"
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

LstmTorso::Config LstmTorso::Config::from(const ParamSet& p) {
  Config c;
  c.hidden = static_cast<int>(p.get_int("hidden"));
  c.bptt = static_cast<int>(p.get_int("bptt"));
  c.shared_critic = p.get_bool("shared_critic");
  return c;
}

ComponentInfo LstmTorso::info() {
  ComponentInfo i;
  i.role = "torso";
  i.name = "lstm";
  i.doc = "one LSTM layer (recurrent PPO as CleanRL's ppo_atari_lstm.py); linear heads on top";
  i.schema = {
      spec::integer("hidden", "128", "LSTM units; default: CleanRL ppo_atari_lstm.py (128)")
          .at_least(1),
      spec::integer("bptt", "0",
                    "truncated BPTT length in steps (0: the whole rollout, as CleanRL)")
          .at_least(0),
      spec::boolean("shared_critic", "true",
                    "actor and critic share the LSTM (CleanRL); false gives the critic its own"),
  };
  return i;
}

void register_torsos(ComponentRegistry& reg) {
  reg.add<MlpTorso>(MlpTorso::info(), [](const ParamSet& p, const BuildContext&) {
    return std::make_unique<MlpTorso>(MlpTorso{MlpTorso::Config::from(p)});
  });
  reg.add<LstmTorso>(LstmTorso::info(), [](const ParamSet& p, const BuildContext&) {
    return std::make_unique<LstmTorso>(LstmTorso{LstmTorso::Config::from(p)});
  });
}

}  // namespace erts
