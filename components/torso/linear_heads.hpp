// The agent's heads as linear layers on a torso's shared features (conv's encoder, mlp_shared's
// trunk, lstm's hidden state): built from a NetRequest's heads (orthogonal, each head's gain),
// run on the features, and their dL/d(features) summed in head order for the trunk's backward
// pass. One piece, so that every torso with a shared trunk draws, orders and sums its heads
// the same way.
#pragma once
#include <span>
#include <vector>

#include "components/nn/mlp.hpp"
#include "components/torso/feedforward_net.hpp"

namespace erts {

class LinearHeads {
 public:
  using Mat = nn::Matrix<float>;
  // One linear layer per request head on `in` features, drawn from `init` in head order.
  LinearHeads(nn::Index in, const std::vector<NetRequest::Head>& heads, rng::Generator& init);

  std::size_t size() const { return heads_.size(); }
  nn::MLP<float>& operator[](std::size_t k) { return heads_[k]; }
  const nn::MLP<float>& operator[](std::size_t k) const { return heads_[k]; }

  // Head k's outputs of the features (kept for backward) into outs (appended).
  void forward(const Mat& features, std::vector<const Mat*>& outs);
  // Adds each head's dL/dparams for d[k] (null: a head the loss does not read) and writes the
  // sum of their dL/d(features) into dfeat, in head order; false when no head has a gradient.
  bool backward(std::span<const Mat* const> d, Mat& dfeat);
  void infer(const float* features, nn::Index n, std::span<float* const> outs);

  // Their parameters (or gradients) appended in head order.
  void append(std::vector<std::span<float>>& groups, bool grads);
  void append(std::vector<std::span<const float>>& drawn) const;
  void zero_grad();
  void copy_from(const LinearHeads& src);
  void polyak_from(const LinearHeads& src, double rho);

 private:
  std::vector<nn::MLP<float>> heads_;
  Mat dfeat_k_;
};

}  // namespace erts
