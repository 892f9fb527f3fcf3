// Affine layer y = W x + b over a batch (in x B -> out x B), and the affine kernels the MLP
// and LSTM share. Parameters are one flat buffer (W column-major out x in, then b), so that a
// network's parameters and gradients are each one contiguous span (Adam, digest, checkpoint).
#pragma once
#include <algorithm>
#include <span>
#include <vector>

#include "components/nn/kernels.hpp"
#include "components/nn/init.hpp"
#include "components/nn/tensor.hpp"

namespace erts::nn {

namespace kernel {
// Y = W X + b, Y resized to (out x B). Each column of Y is the same bits whatever B is and
// whichever instruction set runs (kernels.hpp).
template <class T>
void affine_forward(const ConstMatMap<T>& w, const ConstVecMap<T>& b, const MatIn<T>& x,
                    Matrix<T>& y) {
  y.resize(w.rows(), x.cols());
  gemm(w.rows(), x.cols(), w.cols(), w.data(), w.rows(), x.data(), 1, x.outerStride(), y.data(),
       y.rows(), GemmInit::bias, b.data());
}
// dW += dY X^T, db += row sums of dY (each summed over the batch in order), and dX = W^T dY
// when dx is given; wt is scratch for W^T (grown to in * out, never shrunk: one buffer serves
// layers of different shapes without reallocating).
template <class T>
void affine_backward(const ConstMatMap<T>& w, const MatIn<T>& x, const MatIn<T>& dy,
                     MatMap<T>& dw, VecMap<T>& db, Matrix<T>* dx, Vector<T>& wt) {
  const Index out = w.rows(), in = w.cols(), batch = dy.cols();
  gemm(out, in, batch, dy.data(), dy.outerStride(), x.data(), x.outerStride(), 1, dw.data(), out,
       GemmInit::accumulate);
  // db_i + dY(i, 0) * 1 + dY(i, 1) * 1 + ...: the gemm against a column of ones is exactly
  // the in-order row sum (x * 1 == x), at the kernel's vector width
  gemm(out, 1, batch, dy.data(), dy.outerStride(), ones<T>(batch), 1, batch, db.data(), out,
       GemmInit::accumulate);
  if (dx) {
    if (wt.size() < in * out) wt.resize(in * out);  // Eigen's block: on a cache line
    transpose(out, in, w.data(), out, wt.data());
    dx->resize(in, batch);
    gemm(in, batch, out, wt.data(), in, dy.data(), 1, dy.outerStride(), dx->data(), in,
         GemmInit::zero);
  }
}
}  // namespace kernel

template <class T>
class Linear {
 public:
  // Zero weights and bias; call init() (or write weight()) before use.
  Linear(Index in, Index out)
      : in_(in), out_(out), params_(out * in + out), grads_(out * in + out) {
    // std::fill, not Eigen's setZero: GCC 12 misreads the packet loop on small fixed sizes as
    // an overflow (-Wstringop-overflow) once these are inlined into a caller
    std::fill(params_.data(), params_.data() + params_.size(), T(0));
    std::fill(grads_.data(), grads_.data() + grads_.size(), T(0));
  }

  void init(Init kind, double gain, rng::Generator& rng) {
    init_weight<T>(kind, weight(), gain, rng);
    std::fill(params_.data() + out_ * in_, params_.data() + params_.size(), T(0));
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
    kernel::affine_backward<T>(cweight(), x_, dy, dw, db, dx, wt_);
  }

 private:
  ConstMatMap<T> cweight() const { return ConstMatMap<T>(params_.data(), out_, in_); }
  ConstVecMap<T> cbias() const { return ConstVecMap<T>(params_.data() + out_ * in_, out_); }

  Index in_, out_;
  Vector<T> params_, grads_;
  Matrix<T> x_, y_;
  Vector<T> wt_;
};

}  // namespace erts::nn
