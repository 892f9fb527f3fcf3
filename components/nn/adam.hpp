// Adam (Kingma & Ba 2015) over a flat parameter span, with torch.optim.Adam's update order,
// and global gradient-norm clipping (torch.nn.utils.clip_grad_norm_). Both run in a fixed order
// (no threads) through nn/kernels.hpp, so results are bit-identical run to run and on every
// instruction set the kernels dispatch to.
//
//   erts::nn::Adam<float> adam(q.param_count(), {.lr = 1e-3});
//   double norm = erts::nn::clip_grad_norm<float>(q.grads(), 10.0);  // pre-clip norm
//   adam.step(q.params(), q.grads());
// Several networks trained together (e.g. LSTM torso + MLP heads): clip them jointly with
// the multi-span overload, then one Adam per network (Adam is element-wise, so this equals
// one Adam over the concatenation when all are stepped once per update).
#pragma once
#include <cstdint>
#include <initializer_list>
#include <span>

#include "components/nn/tensor.hpp"

namespace erts::nn {

struct AdamConfig {
  double lr = 1e-3;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double eps = 1e-8;  // added to sqrt(v_hat), as torch
};

template <class T>
class Adam {
 public:
  Adam(Index n, const AdamConfig& cfg)
      : cfg_(cfg), m_(Vector<T>::Zero(n)), v_(Vector<T>::Zero(n)) {}

  // One update: m = b1 m + (1 - b1) g, v = b2 v + (1 - b2) g^2,
  // p -= (lr / (1 - b1^t)) m / (sqrt(v) / sqrt(1 - b2^t) + eps).
  void step(std::span<T> params, std::span<const T> grads);

  const AdamConfig& config() const { return cfg_; }
  void set_lr(double lr) { cfg_.lr = lr; }  // schedules (e.g. CleanRL's linear annealing)
  std::int64_t step_count() const { return t_; }
  // Optimiser state, for checkpoints: restore m, v and the step count to resume exactly.
  std::span<T> m() { return {m_.data(), static_cast<std::size_t>(m_.size())}; }
  std::span<T> v() { return {v_.data(), static_cast<std::size_t>(v_.size())}; }
  std::span<const T> m() const { return {m_.data(), static_cast<std::size_t>(m_.size())}; }
  std::span<const T> v() const { return {v_.data(), static_cast<std::size_t>(v_.size())}; }
  void set_step_count(std::int64_t t) { t_ = t; }

 private:
  AdamConfig cfg_;
  Vector<T> m_, v_;
  std::int64_t t_ = 0;
};

// sqrt(sum of squares) over every span, accumulated in double in order.
template <class T>
double global_norm(std::initializer_list<std::span<const T>> groups);
// Scales the gradients by max_norm / (norm + 1e-6) when norm > max_norm (torch's rule);
// returns the pre-clip global norm (log it: it is a standard training metric).
template <class T>
double clip_grad_norm(std::span<const std::span<T>> groups, double max_norm);
template <class T>
double clip_grad_norm(std::initializer_list<std::span<T>> groups, double max_norm) {
  return clip_grad_norm<T>(std::span<const std::span<T>>(groups.begin(), groups.size()), max_norm);
}
template <class T>
double clip_grad_norm(std::span<T> grads, double max_norm) {
  return clip_grad_norm<T>({grads}, max_norm);
}

extern template class Adam<float>;
extern template class Adam<double>;

}  // namespace erts::nn
