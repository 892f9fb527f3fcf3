// An MLP regressor trained by Adam on minibatches: a float MLP, its Adam, the minibatch loop
// (a minibatch's input columns gathered, one forward, the caller's loss and its gradient, one
// backward, one Adam step, no gradient clipping) and its checkpoint state. What the inputs and
// targets are, the loss, and how the columns of a minibatch are chosen beyond the two schedules
// below are the caller's (components/world_model/dynamics.hpp,
// components/uncertainty/state_uncertainty_net.hpp).
//
//   erts::nn::TrainedMLP m({.in = 3, .out = 1, .width = 64, .depth = 2}, {.lr = 1e-3});
//   m.init(init_rng);
//   auto loss = [&](const Matrix<float>& pred, std::span<const std::int64_t> cols,
//                   Matrix<float>& grad) { ...; return L; };  // dL/dpred into grad (out x B)
//   double mean = m.fit_passes(x, /*epochs=*/2, /*batch_size=*/256, g, loss);
//
// A loss sees the network's output for the minibatch (out x B, column j the prediction for
// input column cols[j]) and writes dL/dpred into grad (resized to out x B by it). The network's
// output stays valid while the loss runs, so it may read it for more than the loss (e.g. new
// sampling priorities).
#pragma once
#include <algorithm>
#include <cstdint>
#include <numeric>
#include <span>
#include <vector>

#include "components/nn/adam.hpp"
#include "components/nn/flat_state.hpp"
#include "components/nn/mlp.hpp"
#include "envs/rng/shuffle.hpp"

namespace erts::nn {

// Shuffled passes over the columns [0, n), one index at a time: each pass is 0, ..., n - 1
// permuted by rng::shuffle from g, drawn when the pass's first index is asked for (so the
// draws sit between the minibatches exactly where the passes begin). n > 0, the same n
// within a pass.
class ShuffledPasses {
 public:
  // The next index asked for begins a new pass.
  void restart() {
    order_.clear();
    pos_ = 0;
  }
  std::int64_t next(std::int64_t n, rng::Generator& g) {
    if (pos_ == order_.size()) {
      order_.resize(static_cast<std::size_t>(n));
      std::iota(order_.begin(), order_.end(), std::int64_t{0});
      rng::shuffle(std::span(order_), g);
      pos_ = 0;
    }
    return order_[pos_++];
  }

 private:
  std::vector<std::int64_t> order_;
  std::size_t pos_ = 0;
};

class TrainedMLP {
 public:
  // The network with all parameters zero (init() draws them) and a fresh Adam.
  TrainedMLP(const MLPConfig& net, const AdamConfig& adam);

  MLP<float>& net() { return net_; }
  const MLP<float>& net() const { return net_; }
  const Adam<float>& adam() const { return adam_; }
  // Draws the network's weights (MLP::init: orthogonal by default, zero biases).
  void init(rng::Generator& g) { net_.init(g); }

  // One Adam step on the columns cols of x (in x N): forward, loss (dL/dpred), backward from
  // zeroed gradients, Adam. Returns the loss.
  template <class Loss>
  double step(const MatIn<float>& x, std::span<const std::int64_t> cols, Loss&& loss);

  // `samples` columns of x drawn one at a time by next() (a column index), in minibatches of
  // B = min(batch_size, samples), every one full: ceil(samples / B) steps, the last of which
  // may draw past `samples`. Returns the mean minibatch loss (0 when samples <= 0).
  template <class Next, class Loss>
  double fit_drawn(const MatIn<float>& x, std::int64_t samples, std::int64_t batch_size,
                   Next&& next, Loss&& loss);

  // `epochs` shuffled passes over the n columns of x (ShuffledPasses from g), each in
  // minibatches of B = min(batch_size, n) in the pass's order, its last one shorter when B
  // does not divide n. Returns the mean minibatch loss (0 when x has no columns).
  template <class Loss>
  double fit_passes(const MatIn<float>& x, int epochs, std::int64_t batch_size, rng::Generator& g,
                    Loss&& loss);

  // Checkpoints: the network's parameters, Adam's moments and its step count.
  void save(FlatWriter& w) const;
  void load(FlatReader& r);

 private:
  MLP<float> net_;
  Adam<float> adam_;
  ShuffledPasses passes_;
  // scratch
  Matrix<float> bx_, grad_;
  std::vector<std::int64_t> idx_;
};

template <class Loss>
double TrainedMLP::step(const MatIn<float>& x, std::span<const std::int64_t> cols, Loss&& loss) {
  const auto m = static_cast<Index>(cols.size());
  bx_.resize(x.rows(), m);
  for (Index j = 0; j < m; ++j) bx_.col(j) = x.col(static_cast<Index>(cols[static_cast<std::size_t>(j)]));
  const Matrix<float>& pred = net_.forward(bx_);
  const double l = loss(pred, cols, grad_);
  net_.zero_grad();
  net_.backward(grad_);
  adam_.step(net_.params(), net_.grads());
  return l;
}

template <class Next, class Loss>
double TrainedMLP::fit_drawn(const MatIn<float>& x, std::int64_t samples, std::int64_t batch_size,
                             Next&& next, Loss&& loss) {
  if (samples <= 0) return 0.0;
  const std::int64_t B = std::min<std::int64_t>(batch_size, samples);
  const std::int64_t batches = (samples + B - 1) / B;
  double sum = 0;
  for (std::int64_t b = 0; b < batches; ++b) {
    idx_.clear();
    for (std::int64_t k = 0; k < B; ++k) idx_.push_back(next());
    sum += step(x, idx_, loss);
  }
  return sum / static_cast<double>(batches);
}

template <class Loss>
double TrainedMLP::fit_passes(const MatIn<float>& x, int epochs, std::int64_t batch_size,
                              rng::Generator& g, Loss&& loss) {
  const std::int64_t n = x.cols();
  if (n == 0) return 0.0;
  const std::int64_t B = std::min<std::int64_t>(batch_size, n);
  passes_.restart();
  double sum = 0;
  std::int64_t batches = 0;
  for (int epoch = 0; epoch < epochs; ++epoch)
    for (std::int64_t start = 0; start < n; start += B) {
      const std::int64_t m = std::min(B, n - start);
      idx_.clear();
      for (std::int64_t k = 0; k < m; ++k) idx_.push_back(passes_.next(n, g));
      sum += step(x, idx_, loss);
      ++batches;
    }
  return sum / static_cast<double>(batches);
}

}  // namespace erts::nn
