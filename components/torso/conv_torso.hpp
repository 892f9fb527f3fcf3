// Torso `conv`: the Nature-DQN convolutional encoder (components/nn/conv.hpp) for image
// observations (a Box of shape H x W x C, HWC: CarRacing-v3's 96 x 96 x 3 frame), shared by
// the actor and the critic, each a linear head on its `features` outputs (CleanRL's
// ppo_atari.py: one network, layer_init std 0.01 for the actor, 1 for the critic). The image
// is scaled by `scale` first (1/255: bytes to [0, 1]), so ppo refuses normalize.obs with it.
// Under dqn the linear Q head sits on it and the target network copies both; a per-state
// temperature under ppo reads its features (the latent), not the pixels (ppo_run.cpp).
#pragma once
#include <memory>
#include <utility>
#include <vector>

#include "components/nn/conv.hpp"
#include "components/torso/linear_heads.hpp"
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
  std::unique_ptr<FeedForwardNet> feedforward(const NetRequest& request,
                                              rng::Generator& init) const override;
  Config config;
  // The encoder for observations of `shape` (H, W, C); throws BadInput for another shape.
  nn::ConvConfig network(const std::vector<int>& shape, const std::string& where) const;
};

// Torso conv's network: the encoder, then a linear layer per head on its features (gain
// heads[k].gain); drawn encoder first, then the heads in order. The heads' gradients with
// respect to the features are summed into the encoder's backward pass. The features are the
// latent state a per-state temperature reads (stop-gradient: it learns from them, the encoder
// does not learn from it).
class ConvNet final : public FeedForwardNet {
 public:
  ConvNet(nn::ConvEncoder<float> enc, LinearHeads heads)
      : enc_(std::move(enc)), heads_(std::move(heads)) {}
  nn::ConvEncoder<float>& encoder() { return enc_; }

  std::unique_ptr<FeedForwardNet> clone() const override {
    return std::make_unique<ConvNet>(enc_, heads_);
  }
  nn::Index in() const override { return enc_.in(); }
  int heads() const override { return static_cast<int>(heads_.size()); }
  int outputs(int head) const override {
    return static_cast<int>(heads_[static_cast<std::size_t>(head)].out());
  }
  void forward(const nn::MatIn<float>& x) override;
  const Mat& out(int head) const override { return *outs_[static_cast<std::size_t>(head)]; }
  void backward(std::span<const Mat* const> d) override;
  void infer(const float* x, nn::Index n, std::span<float* const> outs) override;
  const Vec& single(int head, std::span<const float> x) override;
  nn::Index features() const override { return enc_.out(); }
  const Mat& last_features() const override { return *last_; }
  void features_of(const Mat& x, Mat& out) override;
  std::vector<std::span<float>> groups(bool grads) override;
  std::vector<std::span<const float>> drawn() const override;
  void zero_grad() override;
  void copy_from(const FeedForwardNet& src) override;
  void polyak_from(const FeedForwardNet& src, double rho) override;

 private:
  nn::ConvEncoder<float> enc_;
  LinearHeads heads_;
  std::vector<const Mat*> outs_;
  const Mat* last_ = nullptr;  // the encoder's outputs of its last forward
  Mat dfeat_;
};

}  // namespace erts
