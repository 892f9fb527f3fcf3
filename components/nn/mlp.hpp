// Multi-layer perceptron: depth hidden affine+activation layers of `width` units (or one layer
// per entry of `widths`), then an affine output layer (no activation). Torso, Q-network, policy logits and value head.
//
//   erts::nn::MLPConfig cfg{.in = 4, .out = 2, .width = 64, .depth = 2,
//                           .activation = erts::nn::Activation::relu};
//   erts::nn::MLP<float> q(cfg, init_rng);          // init_rng: the trial's init stream
//   erts::nn::MLP<float> target = q;                // independent copy (own buffers)
//   const auto& qs = q.forward_single(std::span<const float>(obs));  // no heap allocation
//   const auto& out = q.forward(x);                 // x: in x B, one column per sample
//   q.zero_grad(); q.backward(dloss_dout);          // dloss_dout: out x B; grads accumulate
//   adam.step(q.params(), q.grads());
//   target.polyak_update(q, 0.005);                 // or target.copy_params_from(q)
#pragma once
#include <algorithm>
#include <span>
#include <stdexcept>
#include <type_traits>
#include <utility>
#include <vector>

#include "components/nn/kernels.hpp"
#include "components/nn/linear.hpp"

namespace erts::nn {

struct MLPConfig {
  Index in = 0;      // input features
  Index out = 0;     // outputs (Q-values, logits, value)
  Index width = 64;  // units per hidden layer
  Index depth = 2;   // hidden layers; 0 gives a single affine map in -> out
  Activation activation = Activation::tanh;
  Init init = Init::orthogonal;
  double hidden_gain = 1.4142135623730951;  // sqrt(2): CleanRL's layer_init default
  double output_gain = 1.0;                 // CleanRL: 0.01 for policy logits, 1 for values
  // Per-layer hidden widths (CleanRL dqn.py's Q-network: [120, 84]); when non-empty it is the
  // network's hidden layers and width / depth are not read.
  std::vector<Index> widths = {};
};

template <class T>
class MLP {
 public:
  // Weights drawn from init_rng layer by layer (input side first), biases zero.
  MLP(const MLPConfig& cfg, rng::Generator& init_rng) : MLP(cfg) { init(init_rng); }
  // All parameters zero (e.g. a network that will be loaded from a checkpoint).
  explicit MLP(const MLPConfig& cfg);

  void init(rng::Generator& init_rng);

  const MLPConfig& config() const { return cfg_; }
  Index in() const { return cfg_.in; }
  Index out() const { return cfg_.out; }
  Index num_layers() const { return static_cast<Index>(dims_.size()) - 1; }
  Index param_count() const { return params_.size(); }

  // Flat views of every parameter and every gradient, in the same order: layer 0's W
  // (column-major, out x in), layer 0's b, layer 1's W, ...
  std::span<T> params() { return {params_.data(), static_cast<std::size_t>(params_.size())}; }
  std::span<const T> params() const {
    return {params_.data(), static_cast<std::size_t>(params_.size())};
  }
  std::span<T> grads() { return {grads_.data(), static_cast<std::size_t>(grads_.size())}; }
  std::span<const T> grads() const {
    return {grads_.data(), static_cast<std::size_t>(grads_.size())};
  }
  void zero_grad() { grads_.setZero(); }

  MatMap<T> weight(Index l) { return MatMap<T>(params_.data() + w_off_[l], dims_[l + 1], dims_[l]); }
  VecMap<T> bias(Index l) { return VecMap<T>(params_.data() + b_off_[l], dims_[l + 1]); }
  MatMap<T> weight_grad(Index l) {
    return MatMap<T>(grads_.data() + w_off_[l], dims_[l + 1], dims_[l]);
  }
  VecMap<T> bias_grad(Index l) { return VecMap<T>(grads_.data() + b_off_[l], dims_[l + 1]); }

  // Batch forward, X: in x B (one column per sample). Returns out x B, valid until the next
  // forward(). Keeps the activations for backward().
  const Matrix<T>& forward(const MatIn<T>& x);
  // Adds dL/dparams for dL/dY (out x B, of the last forward()) to grads(); writes dL/dX
  // (in x B) when dx is given (e.g. into an LSTM torso below).
  void backward(const MatIn<T>& dy, Matrix<T>* dx = nullptr);

  // One observation (any arithmetic element type, cast to T) -> out values. Allocates nothing
  // on the heap and leaves forward()'s batch state untouched. Valid until the next call.
  template <class U>
  const Vector<T>& forward_single(std::span<const U> x);

  // Inference on n observations (in x n, column-major, one column each) into out (this->out()
  // x n): the same bits as forward()'s columns, without keeping activations for backward()
  // and, once its scratch has grown to the largest n seen, without allocating.
  void infer(const T* x, Index n, T* out);

  // Hard target-network update: parameters := src's (same config required).
  void copy_params_from(const MLP& src);
  // Polyak averaging: parameters := (1 - rho) * parameters + rho * src's parameters.
  void polyak_update(const MLP& src, double rho);

 private:
  ConstMatMap<T> cweight(Index l) const {
    return ConstMatMap<T>(params_.data() + w_off_[l], dims_[l + 1], dims_[l]);
  }
  ConstVecMap<T> cbias(Index l) const {
    return ConstVecMap<T>(params_.data() + b_off_[l], dims_[l + 1]);
  }
  // m is contiguous (a Matrix, a Vector, or a Map of one). float tanh: the kernel (Eigen's
  // bits at the CPU's vector width).
  template <class M>
  void activate(M& m) const {
    if (cfg_.activation == Activation::tanh) {
      if constexpr (std::is_same_v<T, float>)
        kernel::tanh(m.size(), m.data());
      else
        m = m.array().tanh().matrix();
    } else
      m = m.cwiseMax(T(0));
  }
  // delta *= act'(a), with a the activation's output.
  template <class M>
  void activate_backward(M& delta, const M& a) const {
    if (cfg_.activation == Activation::tanh)
      delta.array() *= T(1) - a.array().square();
    else
      kernel::relu_backward(delta.size(), delta.data(), a.data());
  }
  void check_same_shape(const MLP& src) const;

  MLPConfig cfg_;
  std::vector<Index> dims_;          // in, width x depth, out
  std::vector<Index> w_off_, b_off_;  // offsets into params_ / grads_
  Vector<T> params_, grads_;
  std::vector<Matrix<T>> acts_;       // acts_[0] = X, acts_[l + 1] = layer l's output
  // backward scratch: deltas_[l] = dL/d(output of layer l), one buffer per layer so that each
  // keeps its shape from call to call (no reallocation per update)
  std::vector<Matrix<T>> deltas_;
  Vector<T> wt_;                      // backward scratch: a layer's W^T
  std::vector<T> infer_a_, infer_b_;  // infer() scratch, ping-pong, grown on demand
  Vector<T> x1_;                      // forward_single scratch, preallocated
  std::vector<Vector<T>> acts1_;
};

template <class T>
MLP<T>::MLP(const MLPConfig& cfg) : cfg_(cfg) {
  const bool listed = !cfg.widths.empty();
  if (cfg.in <= 0 || cfg.out <= 0 || (!listed && (cfg.depth < 0 || (cfg.depth > 0 && cfg.width <= 0))) ||
      std::any_of(cfg.widths.begin(), cfg.widths.end(), [](Index w) { return w <= 0; }))
    throw std::invalid_argument("MLP: in, out and width must be positive, depth >= 0");
  dims_.push_back(cfg.in);
  if (listed)
    dims_.insert(dims_.end(), cfg.widths.begin(), cfg.widths.end());
  else
    for (Index d = 0; d < cfg.depth; ++d) dims_.push_back(cfg.width);
  dims_.push_back(cfg.out);
  Index off = 0;
  for (Index l = 0; l + 1 < static_cast<Index>(dims_.size()); ++l) {
    w_off_.push_back(off);
    off += dims_[l + 1] * dims_[l];
    b_off_.push_back(off);
    off += dims_[l + 1];
  }
  params_ = Vector<T>::Zero(off);
  grads_ = Vector<T>::Zero(off);
  acts_.resize(dims_.size());
  x1_ = Vector<T>::Zero(cfg.in);
  for (Index l = 0; l < num_layers(); ++l) acts1_.push_back(Vector<T>::Zero(dims_[l + 1]));
}

template <class T>
void MLP<T>::init(rng::Generator& init_rng) {
  for (Index l = 0; l < num_layers(); ++l) {
    const double gain = l + 1 == num_layers() ? cfg_.output_gain : cfg_.hidden_gain;
    init_weight<T>(cfg_.init, weight(l), gain, init_rng);
    bias(l).setZero();
  }
}

template <class T>
const Matrix<T>& MLP<T>::forward(const MatIn<T>& x) {
  if (x.rows() != cfg_.in) throw std::invalid_argument("MLP::forward: input rows != in");
  acts_[0] = x;
  for (Index l = 0; l < num_layers(); ++l) {
    kernel::affine_forward<T>(cweight(l), cbias(l), acts_[l], acts_[l + 1]);
    if (l + 1 < num_layers()) activate(acts_[l + 1]);
  }
  return acts_.back();
}

template <class T>
void MLP<T>::backward(const MatIn<T>& dy, Matrix<T>* dx) {
  if (dy.rows() != cfg_.out || dy.cols() != acts_[0].cols())
    throw std::invalid_argument("MLP::backward: dY shape does not match the last forward");
  const auto L = static_cast<std::size_t>(num_layers());
  deltas_.resize(L);
  deltas_[L - 1] = dy;
  for (Index l = num_layers() - 1; l >= 0; --l) {
    MatMap<T> dw = weight_grad(l);
    VecMap<T> db = bias_grad(l);
    const auto u = static_cast<std::size_t>(l);
    Matrix<T>* down = l > 0 ? &deltas_[u - 1] : dx;
    kernel::affine_backward<T>(cweight(l), acts_[l], deltas_[u], dw, db, down, wt_);
    if (l > 0) activate_backward(deltas_[u - 1], acts_[l]);
  }
}

template <class T>
template <class U>
const Vector<T>& MLP<T>::forward_single(std::span<const U> x) {
  if (static_cast<Index>(x.size()) != cfg_.in)
    throw std::invalid_argument("MLP::forward_single: input size != in");
  for (Index i = 0; i < cfg_.in; ++i) x1_[i] = static_cast<T>(x[static_cast<std::size_t>(i)]);
  for (Index l = 0; l < num_layers(); ++l) {
    const Vector<T>& a = l == 0 ? x1_ : acts1_[static_cast<std::size_t>(l - 1)];
    Vector<T>& y = acts1_[static_cast<std::size_t>(l)];
    // the batch kernel with one column: the same bits as that column of forward()
    kernel::gemm(y.size(), 1, a.size(), cweight(l).data(), y.size(), a.data(), 1, a.size(),
                 y.data(), y.size(), kernel::GemmInit::bias, cbias(l).data());
    if (l + 1 < num_layers()) activate(y);
  }
  return acts1_.back();
}

template <class T>
void MLP<T>::infer(const T* x, Index n, T* out) {
  if (n <= 0) return;
  Index widest = 0;
  for (Index l = 1; l + 1 < static_cast<Index>(dims_.size()); ++l) widest = std::max(widest, dims_[l]);
  const auto need = static_cast<std::size_t>(widest * n);
  if (infer_a_.size() < need) infer_a_.resize(need);
  if (infer_b_.size() < need) infer_b_.resize(need);
  const T* src = x;
  for (Index l = 0; l < num_layers(); ++l) {
    const bool last = l + 1 == num_layers();
    T* dst = last ? out : (l % 2 == 0 ? infer_a_.data() : infer_b_.data());
    const Index rows = dims_[l + 1];
    kernel::gemm(rows, n, dims_[l], cweight(l).data(), rows, src, 1, dims_[l], dst, rows,
                 kernel::GemmInit::bias, cbias(l).data());
    if (!last) {
      MatMap<T> y(dst, rows, n);
      activate(y);
    }
    src = dst;
  }
}

template <class T>
void MLP<T>::check_same_shape(const MLP& src) const {
  if (src.dims_ != dims_) throw std::invalid_argument("MLP: networks differ in shape");
}

template <class T>
void MLP<T>::copy_params_from(const MLP& src) {
  check_same_shape(src);
  params_ = src.params_;
}

template <class T>
void MLP<T>::polyak_update(const MLP& src, double rho) {
  check_same_shape(src);
  const T r = static_cast<T>(rho);
  params_ = (T(1) - r) * params_ + r * src.params_;
}

extern template class MLP<float>;
extern template class MLP<double>;

}  // namespace erts::nn
