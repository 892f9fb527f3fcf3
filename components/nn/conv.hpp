// A convolutional encoder (the Nature-DQN torso of Mnih et al. 2015: conv 32 8x8 stride 4,
// conv 64 4x4 stride 2, conv 64 3x3 stride 1, dense 512, each followed by the activation) from
// images to a feature vector, for pixel observations (CarRacing-v3).
//
// Layout. An image is H x W x C with the channel fastest (HWC: Gymnasium's frame layout), one
// column of H*W*C values per sample in a column-major batch matrix, as every network here
// takes its batch. A conv layer is an affine map over patches: im2col writes each output
// position's k x k x C patch as one column (patch order: kernel row, kernel column, channel,
// the channel fastest, so a kernel row of a patch is one contiguous run of k*C input values),
// and the layer is Y = W X_col + b over all P output positions of all B samples at once
// (cout x P*B). Column b*P + p of Y is output position p of sample b with its cout channels
// together: the next layer's input is HWC again, without a copy. Backward is the affine
// layer's (dW += dY X_col^T, db += row sums, dX_col = W^T dY) and col2im, which adds every
// patch column back onto the input positions it was read from. No padding (valid
// convolutions, as the Nature network).
//
// input_scale multiplies the image as layer 0's patches are gathered (bytes 0..255 to [0, 1] as
// CleanRL's x / 255.0), so the rollout can store the env's values as they are.
//
// Every product runs on the project's deterministic kernels (components/nn/kernels.hpp), so a
// sample's features are the same bits alone or in any batch, on any x86-64 ISA.
//
//   erts::nn::ConvConfig cfg{.height = 64, .width = 64, .channels = 4};   // Nature layers
//   erts::nn::ConvEncoder<float> enc(cfg, init_rng);
//   const auto& f = enc.forward(x);        // x: 64*64*4 x B  ->  f: 512 x B
//   enc.zero_grad(); enc.backward(df);     // df: 512 x B; grads accumulate
#pragma once
#include <span>
#include <stdexcept>
#include <type_traits>
#include <string>
#include <vector>

#include "components/nn/kernels.hpp"
#include "components/nn/linear.hpp"

namespace erts::nn {

struct ConvLayerSpec {
  Index out = 32;     // output channels
  Index kernel = 8;   // k x k
  Index stride = 4;
};

struct ConvConfig {
  Index height = 84, width = 84, channels = 4;  // the input image
  std::vector<ConvLayerSpec> layers = {{32, 8, 4}, {64, 4, 2}, {64, 3, 1}};  // Nature DQN
  Index features = 512;  // the dense layer after the convolutions (0: none, the flattened maps)
  Activation activation = Activation::relu;
  double gain = 1.4142135623730951;  // orthogonal init gain, CleanRL's layer_init(std=sqrt(2))
  double input_scale = 1.0;          // the input is multiplied by this first (1/255: bytes to [0, 1])
};

template <class T>
class ConvEncoder {
 public:
  ConvEncoder(const ConvConfig& cfg, rng::Generator& init_rng) : ConvEncoder(cfg) { init(init_rng); }
  explicit ConvEncoder(const ConvConfig& cfg);
  void init(rng::Generator& init_rng);

  const ConvConfig& config() const { return cfg_; }
  Index in() const { return cfg_.height * cfg_.width * cfg_.channels; }
  Index out() const { return out_; }
  Index num_conv() const { return static_cast<Index>(cfg_.layers.size()); }
  // Output height and width of conv layer l.
  Index out_h(Index l) const { return shape_[static_cast<std::size_t>(l) + 1].h; }
  Index out_w(Index l) const { return shape_[static_cast<std::size_t>(l) + 1].w; }
  // Multiply-adds of one sample's forward pass (the products only).
  double macs_per_sample() const;

  // Conv layers' W (cout x k*k*cin, column-major) and b, then the dense W and b.
  std::span<T> params() { return {params_.data(), static_cast<std::size_t>(params_.size())}; }
  std::span<const T> params() const { return {params_.data(), static_cast<std::size_t>(params_.size())}; }
  std::span<T> grads() { return {grads_.data(), static_cast<std::size_t>(grads_.size())}; }
  std::span<const T> grads() const { return {grads_.data(), static_cast<std::size_t>(grads_.size())}; }
  void zero_grad() { grads_.setZero(); }

  // X: in() x B. Returns out() x B, valid until the next forward; keeps what backward needs.
  const Matrix<T>& forward(const MatIn<T>& x);
  // Adds dL/dparams for dL/dY (out() x B of the last forward) to grads(); dL/dX when dx given.
  void backward(const MatIn<T>& dy, Matrix<T>* dx = nullptr);

 private:
  struct Shape {
    Index h, w, c;
  };
  Index k_of(Index l) const {
    const auto& s = shape_[static_cast<std::size_t>(l)];
    return cfg_.layers[static_cast<std::size_t>(l)].kernel * cfg_.layers[static_cast<std::size_t>(l)].kernel * s.c;
  }
  Index p_of(Index l) const { return out_h(l) * out_w(l); }
  ConstMatMap<T> cw(Index l) const { return ConstMatMap<T>(params_.data() + w_off_[l], rows_[l], cols_[l]); }
  ConstVecMap<T> cb(Index l) const { return ConstVecMap<T>(params_.data() + b_off_[l], rows_[l]); }
  void im2col(Index l, const T* x, Index batch, Matrix<T>& col) const;
  void col2im(Index l, const Matrix<T>& col, Index batch, T* dx) const;
  void activate(Matrix<T>& m) const {
    if (cfg_.activation == Activation::tanh) {
      if constexpr (std::is_same_v<T, float>)
        kernel::tanh(m.size(), m.data());  // Eigen's bits at the CPU's vector width
      else
        m = m.array().tanh().matrix();
    } else {
      m = m.cwiseMax(T(0));
    }
  }
  void activate_backward(T* delta, const T* a, Index n) const {
    if (cfg_.activation == Activation::tanh)
      for (Index i = 0; i < n; ++i) delta[i] *= T(1) - a[i] * a[i];
    else
      kernel::relu_backward(n, delta, a);
  }

  ConvConfig cfg_;
  std::vector<Shape> shape_;            // input of layer l; shape_[L] the last maps
  std::vector<Index> rows_, cols_, w_off_, b_off_;  // per affine map (convs, then the dense)
  Index out_ = 0;
  Vector<T> params_, grads_;
  Matrix<T> x_;                         // the input of the last forward
  std::vector<Matrix<T>> cols_buf_;     // im2col of each conv layer
  std::vector<Matrix<T>> acts_;         // output of each conv layer (cout x P*B), then dense
  Matrix<T> dcol_, dmap_, dflat_;       // backward scratch
  Vector<T> wt_;
  T scale_ = T(1);
};

template <class T>
ConvEncoder<T>::ConvEncoder(const ConvConfig& cfg) : cfg_(cfg) {
  if (cfg.height <= 0 || cfg.width <= 0 || cfg.channels <= 0 || cfg.layers.empty() || cfg.features < 0)
    throw std::invalid_argument("ConvEncoder: the image and at least one conv layer must be given");
  shape_.push_back({cfg.height, cfg.width, cfg.channels});
  scale_ = static_cast<T>(cfg.input_scale);
  Index off = 0;
  for (std::size_t l = 0; l < cfg.layers.size(); ++l) {
    const ConvLayerSpec& s = cfg.layers[l];
    const Shape& in = shape_.back();
    if (s.out <= 0 || s.kernel <= 0 || s.stride <= 0 || s.kernel > in.h || s.kernel > in.w)
      throw std::invalid_argument("ConvEncoder: conv layer " + std::to_string(l) + " (" +
                                  std::to_string(s.kernel) + "x" + std::to_string(s.kernel) +
                                  ") does not fit its " + std::to_string(in.h) + "x" +
                                  std::to_string(in.w) + " input");
    const Index oh = (in.h - s.kernel) / s.stride + 1, ow = (in.w - s.kernel) / s.stride + 1;
    rows_.push_back(s.out);
    cols_.push_back(s.kernel * s.kernel * in.c);
    shape_.push_back({oh, ow, s.out});
  }
  const Shape& last = shape_.back();
  const Index flat = last.h * last.w * last.c;
  if (cfg.features > 0) {
    rows_.push_back(cfg.features);
    cols_.push_back(flat);
    out_ = cfg.features;
  } else {
    out_ = flat;
  }
  for (std::size_t i = 0; i < rows_.size(); ++i) {
    w_off_.push_back(off);
    off += rows_[i] * cols_[i];
    b_off_.push_back(off);
    off += rows_[i];
  }
  params_ = Vector<T>::Zero(off);
  grads_ = Vector<T>::Zero(off);
  cols_buf_.resize(cfg.layers.size());
  acts_.resize(rows_.size());
}

template <class T>
void ConvEncoder<T>::init(rng::Generator& init_rng) {
  for (std::size_t i = 0; i < rows_.size(); ++i) {
    MatMap<T> w(params_.data() + w_off_[i], rows_[i], cols_[i]);
    init_weight<T>(Init::orthogonal, w, cfg_.gain, init_rng);
    VecMap<T>(params_.data() + b_off_[i], rows_[i]).setZero();
  }
}

template <class T>
double ConvEncoder<T>::macs_per_sample() const {
  double m = 0;
  for (Index l = 0; l < num_conv(); ++l) m += double(rows_[l]) * double(cols_[l]) * double(p_of(l));
  if (cfg_.features > 0) m += double(rows_.back()) * double(cols_.back());
  return m;
}

template <class T>
void ConvEncoder<T>::im2col(Index l, const T* x, Index batch, Matrix<T>& col) const {
  const Shape& in = shape_[static_cast<std::size_t>(l)];
  const ConvLayerSpec& s = cfg_.layers[static_cast<std::size_t>(l)];
  const Index K = k_of(l), P = p_of(l), oh = out_h(l), ow = out_w(l), run = s.kernel * in.c;
  col.resize(K, P * batch);
  for (Index b = 0; b < batch; ++b) {
    const T* img = x + b * in.h * in.w * in.c;
    for (Index oy = 0; oy < oh; ++oy)
      for (Index ox = 0; ox < ow; ++ox) {
        T* dst = col.data() + (b * P + oy * ow + ox) * K;
        for (Index ky = 0; ky < s.kernel; ++ky) {
          const T* src = img + ((oy * s.stride + ky) * in.w + ox * s.stride) * in.c;
          if (l == 0 && scale_ != T(1))
            for (Index i = 0; i < run; ++i) dst[ky * run + i] = src[i] * scale_;
          else
            std::copy(src, src + run, dst + ky * run);
        }
      }
  }
}

template <class T>
void ConvEncoder<T>::col2im(Index l, const Matrix<T>& col, Index batch, T* dx) const {
  const Shape& in = shape_[static_cast<std::size_t>(l)];
  const ConvLayerSpec& s = cfg_.layers[static_cast<std::size_t>(l)];
  const Index K = k_of(l), P = p_of(l), oh = out_h(l), ow = out_w(l), run = s.kernel * in.c;
  std::fill(dx, dx + in.h * in.w * in.c * batch, T(0));
  for (Index b = 0; b < batch; ++b) {
    T* img = dx + b * in.h * in.w * in.c;
    for (Index oy = 0; oy < oh; ++oy)
      for (Index ox = 0; ox < ow; ++ox) {
        const T* src = col.data() + (b * P + oy * ow + ox) * K;
        for (Index ky = 0; ky < s.kernel; ++ky) {
          T* d = img + ((oy * s.stride + ky) * in.w + ox * s.stride) * in.c;
          const T* r = src + ky * run;
          for (Index i = 0; i < run; ++i) d[i] += r[i];
        }
      }
  }
  if (l == 0 && scale_ != T(1))
    for (Index i = 0; i < in.h * in.w * in.c * batch; ++i) dx[i] *= scale_;
}

template <class T>
const Matrix<T>& ConvEncoder<T>::forward(const MatIn<T>& x) {
  if (x.rows() != in()) throw std::invalid_argument("ConvEncoder::forward: input rows != H*W*C");
  const Index batch = x.cols();
  x_ = x;
  const T* input = x_.data();
  for (Index l = 0; l < num_conv(); ++l) {
    const auto u = static_cast<std::size_t>(l);
    im2col(l, input, batch, cols_buf_[u]);
    kernel::affine_forward<T>(cw(l), cb(l), cols_buf_[u], acts_[u]);
    activate(acts_[u]);
    input = acts_[u].data();
  }
  if (cfg_.features == 0) {
    // The last maps, flattened per sample (HWC), are the features.
    const Shape& s = shape_.back();
    Matrix<T>& a = acts_.back();
    a.resize(s.h * s.w * s.c, batch);  // same storage order: cout x P*B is (cout*P) x B
    return a;
  }
  const Index L = num_conv();
  const Shape& s = shape_.back();
  const ConstMatMap<T> flat(acts_[static_cast<std::size_t>(L - 1)].data(), s.h * s.w * s.c, batch);
  kernel::affine_forward<T>(cw(L), cb(L), flat, acts_[static_cast<std::size_t>(L)]);
  activate(acts_[static_cast<std::size_t>(L)]);
  return acts_[static_cast<std::size_t>(L)];
}

template <class T>
void ConvEncoder<T>::backward(const MatIn<T>& dy, Matrix<T>* dx) {
  const Index batch = x_.cols(), L = num_conv();
  if (dy.rows() != out_ || dy.cols() != batch)
    throw std::invalid_argument("ConvEncoder::backward: dY shape does not match the last forward");
  const Shape& s = shape_.back();
  // d(last maps), as cout x P*B
  dmap_ = dy;
  if (cfg_.features > 0) {
    const auto u = static_cast<std::size_t>(L);
    activate_backward(dmap_.data(), acts_[u].data(), dmap_.size());
    MatMap<T> dw(grads_.data() + w_off_[u], rows_[u], cols_[u]);
    VecMap<T> db(grads_.data() + b_off_[u], rows_[u]);
    const ConstMatMap<T> flat(acts_[u - 1].data(), s.h * s.w * s.c, batch);
    kernel::affine_backward<T>(cw(L), flat, dmap_, dw, db, &dflat_, wt_);
    dmap_.swap(dflat_);
  }
  for (Index l = L - 1; l >= 0; --l) {
    const auto u = static_cast<std::size_t>(l);
    const Matrix<T>& a = acts_[u];
    activate_backward(dmap_.data(), a.data(), a.size());
    const ConstMatMap<T> dY(dmap_.data(), rows_[u], p_of(l) * batch);
    MatMap<T> dw(grads_.data() + w_off_[u], rows_[u], cols_[u]);
    VecMap<T> db(grads_.data() + b_off_[u], rows_[u]);
    const bool need_dx = l > 0 || dx;
    kernel::affine_backward<T>(cw(l), cols_buf_[u], dY, dw, db, need_dx ? &dcol_ : nullptr, wt_);
    if (!need_dx) break;
    const Shape& in = shape_[u];
    Matrix<T>& target = l > 0 ? dflat_ : *dx;
    target.resize(in.h * in.w * in.c, batch);
    col2im(l, dcol_, batch, target.data());
    if (l > 0) dmap_.swap(dflat_);
  }
}

}  // namespace erts::nn
