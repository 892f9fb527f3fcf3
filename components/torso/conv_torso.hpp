// Torso `conv`: the Nature-DQN convolutional encoder (components/nn/conv.hpp) for image
// observations (a Box of shape H x W x C, HWC: CarRacing-v3's 96 x 96 x 3 frame), shared by
// the actor and the critic, each a linear head on its `features` outputs (CleanRL's
// ppo_atari.py: one network, layer_init std 0.01 for the actor, 1 for the critic). The image
// is scaled by `scale` first (1/255: bytes to [0, 1]), so ppo refuses normalize.obs with it.
// Under dqn the linear Q head sits on it and the target network copies both; a per-state
// temperature under ppo reads its features (the latent), not the pixels (ppo_run.cpp).
#pragma once
#include "components/nn/conv.hpp"
#include "components/registry.hpp"
#include "components/torso/torso.hpp"

namespace erts {

struct ConvTorso final : Torso {
  struct Config {
    int features = 512;           // Nature DQN's dense layer (Mnih et al. 2015; CleanRL ppo_atari.py)
    double scale = 1.0 / 255.0;   // CleanRL ppo_atari.py: x / 255.0
    bool operator==(const Config&) const = default;
    static Config from(const ParamSet& p);
  };
  static ComponentInfo info();
  ConvTorso();
  explicit ConvTorso(const Config& c) : config(c) {}
  void build_with(TorsoBuilder& b) const override { b.build(*this); }
  Config config;
  // The encoder for observations of `shape` (H, W, C); throws BadInput for another shape.
  nn::ConvConfig network(const std::vector<int>& shape, const std::string& where) const;
};

}  // namespace erts
