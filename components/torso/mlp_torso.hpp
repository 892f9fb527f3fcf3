// Torso `mlp`: `depth` hidden layers of `width` units (or `widths`, one per layer: CleanRL
// dqn.py's [120, 84]) with `activation`, between the observation and an agent's heads. Its
// feed-forward network gives each head an MLP of its own (MlpNet: dqn's Q-network, grpo's
// policy; CleanRL's separate actor and critic), drawn head by head.
#pragma once
#include <memory>
#include <utility>
#include <vector>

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
  std::unique_ptr<FeedForwardNet> feedforward(const NetRequest& request,
                                              rng::Generator& init) const override;

  Config config;
  // The network in -> torso -> out (a linear head of `out` units on top of the torso).
  nn::MLPConfig network(int in, int out) const;
};

// Torso mlp's network: head k is an MLP of its own from the observation (its last layer of
// gain heads[k].gain), the heads drawn in order. No head shares a parameter with another.
class MlpNet final : public FeedForwardNet {
 public:
  explicit MlpNet(std::vector<nn::MLP<float>> nets) : nets_(std::move(nets)) {}
  nn::MLP<float>& network(int head) { return nets_[static_cast<std::size_t>(head)]; }

  std::unique_ptr<FeedForwardNet> clone() const override { return std::make_unique<MlpNet>(nets_); }
  nn::Index in() const override { return nets_.front().in(); }
  int heads() const override { return static_cast<int>(nets_.size()); }
  int outputs(int head) const override { return static_cast<int>(nets_[static_cast<std::size_t>(head)].out()); }
  void forward(const nn::MatIn<float>& x) override;
  const Mat& out(int head) const override { return *outs_[static_cast<std::size_t>(head)]; }
  void backward(std::span<const Mat* const> d) override;
  void infer(const float* x, nn::Index n, std::span<float* const> outs) override;
  const Vec& single(int head, std::span<const float> x) override {
    return nets_[static_cast<std::size_t>(head)].forward_single(x);
  }
  std::vector<std::span<float>> groups(bool grads) override;
  std::vector<std::span<const float>> drawn() const override;
  void zero_grad() override;
  void copy_from(const FeedForwardNet& src) override;
  void polyak_from(const FeedForwardNet& src, double rho) override;

 private:
  std::vector<nn::MLP<float>> nets_;
  std::vector<const Mat*> outs_;
};

}  // namespace erts
