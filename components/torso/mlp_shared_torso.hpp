// Torso `mlp_shared`: one MLP trunk of `depth` hidden layers of `width` units, shared by all
// of the agent's heads, each head a linear layer on the trunk's last hidden layer. Under ppo
// it is the shared actor-critic network (SB3's share_features_extractor; Andrychowicz et al.
// 2021, "What Matters in On-Policy Reinforcement Learning?", compare it with the separate
// networks of torso mlp, CleanRL's). With one head (dqn, grpo) it computes torso mlp's network:
// the same initial parameters, outputs and gradients (its parameter groups differ, so the
// gradient norm sums them in another order). Initialised as mlp is (orthogonal, gain sqrt(2)
// on the hidden layers, each head's gain on its layer); a per-state temperature reads the
// observation, as under mlp.
#pragma once
#include <memory>
#include <utility>
#include <vector>

#include "components/nn/mlp.hpp"
#include "components/torso/linear_heads.hpp"
#include "components/registry.hpp"
#include "components/torso/torso.hpp"

namespace erts {

struct MlpSharedTorso final : Torso {
  struct Config {
    int width = 64;  // SB3's net_arch [64, 64], as torso mlp
    int depth = 2;
    nn::Activation activation = nn::Activation::tanh;  // CleanRL ppo.py's actor and critic
    bool operator==(const Config&) const = default;
    static Config from(const ParamSet& p);
  };
  static ComponentInfo info();
  MlpSharedTorso() = default;
  explicit MlpSharedTorso(const Config& c) : config(c) {}
  std::unique_ptr<FeedForwardNet> feedforward(const NetRequest& request,
                                              rng::Generator& init) const override;
  Config config;
};

// The trunk is an nn::MLP whose output layer is the last hidden layer (activated here), so
// every product runs on the nn kernels: a column's outputs are the same bits in any batch.
// Drawn: the trunk, then the heads in order. The heads' dL/d(features) are summed (in head
// order) into the trunk's backward pass.
class MlpSharedNet final : public FeedForwardNet {
 public:
  MlpSharedNet(nn::MLP<float> trunk, LinearHeads heads, nn::Activation activation)
      : trunk_(std::move(trunk)), heads_(std::move(heads)), act_(activation) {}
  std::unique_ptr<FeedForwardNet> clone() const override {
    return std::make_unique<MlpSharedNet>(trunk_, heads_, act_);
  }
  nn::Index in() const override { return trunk_.in(); }
  int heads() const override { return static_cast<int>(heads_.size()); }
  int outputs(int head) const override {
    return static_cast<int>(heads_[static_cast<std::size_t>(head)].out());
  }
  void forward(const nn::MatIn<float>& x) override;
  const Mat& out(int head) const override { return *outs_[static_cast<std::size_t>(head)]; }
  void backward(std::span<const Mat* const> d) override;
  void infer(const float* x, nn::Index n, std::span<float* const> outs) override;
  const Vec& single(int head, std::span<const float> x) override;
  std::vector<std::span<float>> groups(bool grads) override;
  std::vector<std::span<const float>> drawn() const override;
  void zero_grad() override;
  void copy_from(const FeedForwardNet& src) override;
  void polyak_from(const FeedForwardNet& src, double rho) override;

 private:
  template <class M>
  void activate(M& m) const;  // m := act(m), in place
  nn::MLP<float> trunk_;
  LinearHeads heads_;
  nn::Activation act_;
  std::vector<const Mat*> outs_;
  Mat features_, infer_features_, dfeat_;
  Vec single_features_;
};

}  // namespace erts
