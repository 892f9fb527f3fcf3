// Torso lstm's parameters and registry entry (components/torso/lstm_torso.hpp).
#include "components/torso/lstm_torso.hpp"

#include "core/config_fields.hpp"

namespace erts {

namespace {
const std::vector<Param<LstmTorso::Config>>& lstm_torso_params() {
  static const std::vector<Param<LstmTorso::Config>> p = {
      param(&LstmTorso::Config::hidden, "hidden",
            "LSTM units; default: CleanRL ppo_atari_lstm.py (128)")
          .at_least(1),
      param(&LstmTorso::Config::bptt, "bptt",
            "truncated BPTT length in steps (0: the whole rollout, as CleanRL)")
          .at_least(0),
      param(&LstmTorso::Config::shared_critic, "shared_critic",
            "actor and critic share the LSTM (CleanRL); false gives the critic its own"),
  };
  return p;
}
}  // namespace

LstmTorso::Config LstmTorso::Config::from(const ParamSet& p) {
  return config_of(lstm_torso_params(), p);
}

ComponentInfo LstmTorso::info() {
  ComponentInfo i;
  i.role = "torso";
  i.name = "lstm";
  i.doc = "one LSTM layer (recurrent PPO as CleanRL's ppo_atari_lstm.py); linear heads on top";
  i.schema = schema_of(lstm_torso_params());
  i.provides = [](const ParamSet&) { return std::vector<std::string>{std::string(kRecurrentTorso)}; };
  return i;
}

LstmTorso::LstmTorso() = default;

}  // namespace erts
