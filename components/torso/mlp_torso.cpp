#include "components/torso/mlp_torso.hpp"

#include <memory>

#include "components/torso/conv_torso.hpp"
#include "components/torso/lstm_torso.hpp"
#include "core/config_fields.hpp"
#include "core/error.hpp"

namespace erts {

namespace {
const std::vector<Param<MlpTorso::Config>>& mlp_torso_params() {
  static const std::vector<Param<MlpTorso::Config>> p = {
      param(&MlpTorso::Config::width, "width",
            "units per hidden layer; default: SB3 net_arch [64, 64]")
          .at_least(1),
      param(&MlpTorso::Config::depth, "depth", "hidden layers; default: SB3 net_arch [64, 64]")
          .at_least(0),
      choice(&MlpTorso::Config::activation, "activation", nn::activation_choices(),
             "hidden activation; default relu (SB3 DQN, CleanRL dqn.py)"),
      param(&MlpTorso::Config::widths, "widths",
            "one width per hidden layer, in place of width and depth (CleanRL "
            "dqn.py's Q-network: [120, 84]); default: width x depth")
          .at_least(1)
          .not_in_id_at_default()};
  return p;
}
}  // namespace

MlpTorso::Config MlpTorso::Config::from(const ParamSet& p) {
  return config_of(mlp_torso_params(), p);
}

nn::MLPConfig MlpTorso::network(int in, int out) const {
  nn::MLPConfig m;
  m.in = in;
  m.out = out;
  m.width = config.width;
  m.depth = config.depth;
  m.activation = config.activation;
  m.widths.assign(config.widths.begin(), config.widths.end());
  // Orthogonal init with gain sqrt(2) on hidden layers and 1 on the head: CleanRL's
  // layer_init (nn::MLPConfig's defaults).
  return m;
}

ComponentInfo MlpTorso::info() {
  ComponentInfo i;
  i.role = "torso";
  i.name = "mlp";
  i.doc = "fully connected torso: depth layers of width units (orthogonal init, CleanRL)";
  i.schema = schema_of(mlp_torso_params());
  i.check = [](const ParamSet& p) {
    if (!p.was_given("widths")) return;
    for (const char* k : {"width", "depth"})
      if (p.was_given(k))
        throw BadInput(p.where(k) + ": torso mlp: give either widths (" + p.where("widths") +
                       ") or width and depth, not both");
  };
  return i;
}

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

namespace {
const std::vector<Param<ConvTorso::Config>>& conv_torso_params() {
  static const std::vector<Param<ConvTorso::Config>> p = {
      param(&ConvTorso::Config::features, "features",
            "units of the dense layer; default: Nature DQN (512)")
          .at_least(1),
      param(&ConvTorso::Config::scale, "scale",
            "input multiplier; default 1/255 (CleanRL ppo_atari.py: x / 255.0)")
          .above(0)};
  return p;
}
}  // namespace

ConvTorso::Config ConvTorso::Config::from(const ParamSet& p) {
  return config_of(conv_torso_params(), p);
}

nn::ConvConfig ConvTorso::network(const std::vector<int>& shape, const std::string& where) const {
  if (shape.size() != 3)
    throw BadInput(where + ": torso conv needs image observations (a Box of shape H x W x C), got " +
                   std::to_string(shape.size()) + " dimension(s)");
  nn::ConvConfig c;
  c.height = shape[0];
  c.width = shape[1];
  c.channels = shape[2];
  c.features = config.features;
  c.input_scale = config.scale;
  const nn::Index k = c.layers[0].kernel;
  if (c.height < 36 || c.width < 36)
    throw BadInput(where + ": torso conv's Nature layers need images of at least 36 x 36, got " +
                   std::to_string(c.height) + " x " + std::to_string(c.width) + " (kernel " +
                   std::to_string(k) + ")");
  return c;
}

ComponentInfo ConvTorso::info() {
  ComponentInfo i;
  i.role = "torso";
  i.name = "conv";
  i.doc = "Nature-DQN conv encoder (32 8x8/4, 64 4x4/2, 64 3x3/1, dense; ReLU) for H x W x C images, "
          "shared by linear actor and critic heads (CleanRL ppo_atari.py)";
  i.schema = schema_of(conv_torso_params());
  return i;
}

MlpTorso::MlpTorso() = default;
LstmTorso::LstmTorso() = default;
ConvTorso::ConvTorso() = default;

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
}

}  // namespace erts
