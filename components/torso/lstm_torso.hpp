// Torso `lstm`: one LSTM layer of `hidden` units between the observation and an agent's
// heads (recurrent PPO as CleanRL's ppo_atari_lstm.py: the state is reset at episode starts,
// stored at each rollout's start and recomputed through each rollout in the update). Only an
// agent with a recurrent path takes it (ppo); dqn and grpo reject it before anything runs
// (ComponentInfo::role_types).
#pragma once
#include "components/nn/lstm.hpp"
#include "components/registry.hpp"
#include "components/torso/torso.hpp"

namespace erts {

struct LstmTorso final : Torso {
  struct Config {
    int hidden = 128;       // CleanRL ppo_atari_lstm.py: nn.LSTM(512, 128)
    int bptt = 0;           // truncated BPTT length in steps; 0: through the whole rollout
    bool shared_critic = true;  // actor and critic share the LSTM (CleanRL); false: one each
    bool operator==(const Config&) const = default;
    static Config from(const ParamSet& p);
  };
  static ComponentInfo info();
  LstmTorso();
  explicit LstmTorso(const Config& c) : config(c) {}
  void build_with(TorsoBuilder& b) const override { b.build(*this); }
  Config config;
  nn::LSTMConfig network(int in) const {
    return {.in = in, .hidden = config.hidden, .bptt_length = config.bptt};
  }
};

}  // namespace erts
