// Affine layer y = W x + b over a batch (in x B -> out x B), and the affine kernels the MLP
// and LSTM share. Parameters are one flat buffer (W column-major out x in, then b), so that a
// network's parameters and gradients are each one contiguous span (Adam, digest, checkpoint).
#pragma once
#include <span>

#include "components/nn/init.hpp"
#include "components/nn/tensor.hpp"

namespace erts::nn {

namespace kernel {
// Y = W X + b, Y resized to (out x B).
template <class T>
void affine_forward(const ConstMatMap<T>& w, const ConstVecMap<T>& b, const MatIn<T>& x,
                    Matrix<T>& y) {
  y.resize(w.rows(), x.cols());
  y.noalias() = w * x;
  y.colwise() += b;
}
// dW += dY X^T, db += row sums of dY, and dX = W^T dY when dx is given.
template <class T>
void affine_backward(const ConstMatMap<T>& w, const MatIn<T>& x, const MatIn<T>& dy,
                     MatMap<T>& dw, VecMap<T>& db, Matrix<T>* dx) {
  dw.noalias() += dy * x.transpose();
  db += dy.rowwise().sum();
  if (dx) {
    dx->resize(w.cols(), dy.cols());
    dx->noalias() = w.transpose() * dy;
  }
}
}  // namespace kernel

template <class T>
class Linear {
 public:
  // Zero weights and bias; call init() (or write weight()) before use.
  Linear(Index in, Index out)
      : in_(in), out_(out), params_(Vector<T>::Zero(out * in + out)), grads_(params_) {}

  void init(Init kind, double gain, rng::Generator& rng) {
    init_weight<T>(kind, weight(), gain, rng);
    bias().setZero();
  }

  Index in() const { return in_; }
  Index out() const { return out_; }
  Index param_count() const { return params_.size(); }

  std::span<T> params() { return {params_.data(), static_cast<std::size_t>(params_.size())}; }
  std::span<const T> params() const {
    return {params_.data(), static_cast<std::size_t>(params_.size())};
  }
  std::span<T> grads() { return {grads_.data(), static_cast<std::size_t>(grads_.size())}; }
  std::span<const T> grads() const {
    return {grads_.data(), static_cast<std::size_t>(grads_.size())};
  }
  void zero_grad() { grads_.setZero(); }

  MatMap<T> weight() { return MatMap<T>(params_.data(), out_, in_); }
  VecMap<T> bias() { return VecMap<T>(params_.data() + out_ * in_, out_); }
  MatMap<T> weight_grad() { return MatMap<T>(grads_.data(), out_, in_); }
  VecMap<T> bias_grad() { return VecMap<T>(grads_.data() + out_ * in_, out_); }

  // Y = W X + b for X (in x B); keeps X for backward().
  const Matrix<T>& forward(const MatIn<T>& x) {
    x_ = x;
    kernel::affine_forward<T>(cweight(), cbias(), x_, y_);
    return y_;
  }
  // Adds dL/dW and dL/db (from dL/dY of the last forward) to grads(); writes dL/dX if asked.
  void backward(const MatIn<T>& dy, Matrix<T>* dx = nullptr) {
    MatMap<T> dw = weight_grad();
    VecMap<T> db = bias_grad();
    kernel::affine_backward<T>(cweight(), x_, dy, dw, db, dx);
  }

 private:
  ConstMatMap<T> cweight() const { return ConstMatMap<T>(params_.data(), out_, in_); }
  ConstVecMap<T> cbias() const { return ConstVecMap<T>(params_.data() + out_ * in_, out_); }

  Index in_, out_;
  Vector<T> params_, grads_;
  Matrix<T> x_, y_;
};

}  // namespace erts::nn
