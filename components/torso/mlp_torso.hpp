// Torso `mlp`: `depth` hidden layers of `width` units (or `widths`, one per layer: CleanRL
// dqn.py's [120, 84]) with `activation`, between the
// observation and an agent's heads. A torso component is a description: the agent builds its
// networks from it (dqn builds the online Q-network and its target from one torso, the heads
// sized by the env).
#pragma once
#include "components/nn/mlp.hpp"
#include "components/registry.hpp"
#include "components/torso/torso.hpp"

namespace erts {

struct MlpTorso final : Torso {
  struct Config {
    int width = 64;  // SB3's DQN/PPO net_arch [64, 64]
    int depth = 2;
    nn::Activation activation = nn::Activation::relu;  // SB3 DQN and CleanRL dqn.py use ReLU
    std::vector<int> widths;  // per-layer widths; when given, in place of width x depth
    bool operator==(const Config&) const = default;
    static Config from(const ParamSet& p);
  };
  static ComponentInfo info();
  MlpTorso();
  explicit MlpTorso(const Config& c) : config(c) {}
  void build_with(TorsoBuilder& b) const override { b.build(*this); }

  Config config;
  // The network in -> torso -> out (a linear head of `out` units on top of the torso).
  nn::MLPConfig network(int in, int out) const;
};

void register_torsos(ComponentRegistry& reg);

}  // namespace erts
