// LSTM layer (Hochreiter & Schmidhuber 1997; gate order i, f, g, o as torch.nn.LSTM) with
// backpropagation through time over a batch of sequences, truncated every bptt_length steps.
//
//   z_t = W_x x_t + W_h h_{t-1} + b;  i, f, o = sigmoid(z), g = tanh(z)
//   c_t = f * c_{t-1} + i * g;        h_t = o * tanh(c_t)
//
// Every product (W_x X, W_h h_{t-1}, step_single's and step_batch's, and backward's dW_x, dW_h,
// db, dX and W_h^T dz) runs on nn/kernels.hpp's gemm: each element summed left to right, lanes
// over independent output elements, so the bits do not depend on the instruction set
// dispatched to, the batch size or the column (step_single is forward's column bit for bit).
// In float, a step's element-wise work is one kernel each way (kernel::lstm_forward_cell: the
// gates with Eigen's logistic and tanh bits, the cell, tanh c, h; kernel::lstm_backward_cell:
// dz and the carried dc), lane by lane at the CPU's vector width with the same bits on every
// ISA. In double, the gates are GateMath's Eigen packets below (the build's baseline ISA, so
// runtime dispatch cannot change them either) and the cell Eigen's array expressions.
//
// Sequences are time-major column blocks: column t * B + b of X (in x T*B) is sample b at
// step t, and forward() returns every h_t in the same layout (hidden x T*B).
// Truncated BPTT with length K: the sequence is cut into chunks [0, K), [K, 2K), ...; the
// state entering a chunk is treated as a constant, so no gradient crosses a chunk boundary
// (every chunk still starts from the true carried-over state). K = 0 is full BPTT.
// Episode boundaries inside a sequence: resets[t * B + b] = 1 zeroes the state entering step
// t of sample b (CleanRL's ppo_atari_lstm (1 - done) * h), and no gradient flows through it.
//
//   erts::nn::LSTM<float> lstm({.in = obs_dim, .hidden = 128, .bptt_length = 16}, init_rng);
//   Vector<float> h = Vector<float>::Zero(128), c = h;
//   lstm.step_single(std::span<const float>(obs), h, c);   // rollout: no heap allocation
//   const auto& hs = lstm.forward(x, B, h0, c0, resets);   // training: hidden x T*B
//   lstm.backward(dloss_dhs, &dx);                         // grads accumulate
#pragma once
#include <algorithm>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include "components/nn/init.hpp"
#include "components/nn/kernels.hpp"
#include "components/nn/tensor.hpp"

namespace erts::nn {

struct LSTMConfig {
  Index in = 0;           // input features
  Index hidden = 128;     // hidden (and cell) units
  Index bptt_length = 0;  // truncated BPTT length K in steps; 0: full BPTT
  Init init = Init::orthogonal;  // W_x and W_h each initialised whole (CleanRL), biases zero
  double gain = 1.0;
  double forget_bias = 0.0;  // initial b_f; Jozefowicz et al. (2015) recommend 1
};

// Eigen's logistic and tanh on n contiguous values, through Eigen's packet code only. An Eigen
// loop sends its unaligned head and its tail through the scalar path, whose bits differ from
// the packet path's (40 of 2000 floats in a check), so where a value sat in memory would change
// its result; here the values are copied into an aligned scratch padded to whole packets
// (16 values, any packet width), evaluated there, and copied back. Eigen is compiled for the
// build's baseline ISA (no -march: SSE2, no FMA), and the kernels' runtime dispatch does not
// reach it: the same bits on every x86-64 CPU. (A build with -mfma or -march=native changes
// Eigen's bits: checked, the float logistic and tanh of 2^20 inputs differ; -mavx2 alone does
// not.) float: Eigen's logistic and its rational tanh. double: Eigen 3.4 has no packet tanh
// (it would call glibc's, whose expm1 is chosen per CPU by ifunc), so tanh is built from the
// packet exp: tanh x = sign(x) (1 - e) / (1 + e), e = exp(-2|x|), and for |x| < 1/8 the odd
// Taylor series through x^15 (truncation error below 1e-17 relative).
template <class T>
struct GateMath {
  using Arr = Eigen::Array<T, Eigen::Dynamic, 1>;
  using Buf = Eigen::Map<Arr, Eigen::Aligned16>;
  static void sigmoid(T* p, Index n, Vector<T>& scratch) {
    Buf s = load(p, n, scratch);
    s = s.logistic();
    store(s, p, n);
  }
  static void tanh(T* p, Index n, Vector<T>& scratch) {
    if constexpr (std::is_same_v<T, float>) {
      kernel::tanh(n, p);  // Eigen's packet bits at the CPU's vector width (kernels.hpp)
    } else {
      Buf s = load(p, n, scratch);
      const auto x2 = s * s;
      const auto series =
          s * (T(1) + x2 * (T(-1) / 3 + x2 * (T(2) / 15 + x2 * (T(-17) / 315 +
          x2 * (T(62) / 2835 + x2 * (T(-1382) / 155925 + x2 * (T(21844) / 6081075 +
          x2 * (T(-929569) / 638512875))))))));
      const auto e = (T(-2) * s.abs()).exp();
      const auto big = (T(1) - e) / (T(1) + e);
      s = (s.abs() < T(0.125)).select(series, (s < T(0)).select(-big, big));
      store(s, p, n);
    }
  }

 private:
  static Buf load(const T* p, Index n, Vector<T>& scratch) {
    const Index m = (n + 15) / 16 * 16;
    if (scratch.size() < m) scratch.resize(m);
    Buf s(scratch.data(), m);
    for (Index i = 0; i < n; ++i) s[i] = p[i];
    for (Index i = n; i < m; ++i) s[i] = T(0);
    return s;
  }
  static void store(const Buf& s, T* p, Index n) {
    for (Index i = 0; i < n; ++i) p[i] = s[i];
  }
};

template <class T>
class LSTM {
 public:
  LSTM(const LSTMConfig& cfg, rng::Generator& init_rng) : LSTM(cfg) { init(init_rng); }
  explicit LSTM(const LSTMConfig& cfg);  // all parameters zero
  void init(rng::Generator& init_rng);   // W_x, then W_h, from init_rng

  const LSTMConfig& config() const { return cfg_; }
  Index in() const { return cfg_.in; }
  Index hidden() const { return cfg_.hidden; }
  Index param_count() const { return params_.size(); }
  // Flat layout: W_x (4H x in, column-major), W_h (4H x H), b (4H).
  std::span<T> params() { return {params_.data(), static_cast<std::size_t>(params_.size())}; }
  std::span<const T> params() const {
    return {params_.data(), static_cast<std::size_t>(params_.size())};
  }
  std::span<T> grads() { return {grads_.data(), static_cast<std::size_t>(grads_.size())}; }
  std::span<const T> grads() const {
    return {grads_.data(), static_cast<std::size_t>(grads_.size())};
  }
  void zero_grad() { grads_.setZero(); }
  void copy_params_from(const LSTM& src);

  MatMap<T> w_x() { return MatMap<T>(params_.data(), 4 * cfg_.hidden, cfg_.in); }
  MatMap<T> w_h() { return MatMap<T>(params_.data() + wh_off_, 4 * cfg_.hidden, cfg_.hidden); }
  VecMap<T> b() { return VecMap<T>(params_.data() + b_off_, 4 * cfg_.hidden); }

  // X: in x (T * batch), h0, c0: hidden x batch; resets empty or of size T * batch.
  // Returns h_t for every step (hidden x T * batch); keeps what backward() needs.
  const Matrix<T>& forward(const MatIn<T>& x, Index batch, const MatIn<T>& h0,
                           const MatIn<T>& c0, std::span<const std::uint8_t> resets = {});
  const Matrix<T>& final_h() const { return h_cur_; }  // h_{T-1}, hidden x batch
  const Matrix<T>& final_c() const { return c_cur_; }

  // dL/dh_t for every step of the last forward() (hidden x T * batch) -> adds dL/dparams to
  // grads() under the truncation rule above; writes dL/dX, dL/dh0, dL/dc0 when given (the
  // initial state belongs to chunk 0).
  void backward(const MatIn<T>& dh, Matrix<T>* dx = nullptr, Matrix<T>* dh0 = nullptr,
                Matrix<T>* dc0 = nullptr);

  // One step of one sample, state updated in place; allocates nothing on the heap.
  template <class U>
  void step_single(std::span<const U> x, Eigen::Ref<Vector<T>> h, Eigen::Ref<Vector<T>> c);
  // One step of n samples at once (x: in x n, h and c: hidden x n, contiguous, updated in
  // place): each column is step_single's bits, with the products read once for all n. No heap
  // allocation once a call has grown the scratch to n.
  void step_batch(const T* x, Index n, T* h, T* c);

 private:
  ConstMatMap<T> cw_x() const { return ConstMatMap<T>(params_.data(), 4 * cfg_.hidden, cfg_.in); }
  ConstMatMap<T> cw_h() const {
    return ConstMatMap<T>(params_.data() + wh_off_, 4 * cfg_.hidden, cfg_.hidden);
  }
  ConstVecMap<T> cb() const { return ConstVecMap<T>(params_.data() + b_off_, 4 * cfg_.hidden); }
  // One step's element-wise forward for n columns (z: 4H x n pre-activations, the others
  // H x n): the gates in place (sigmoid on i, f, o, tanh on g), c = f c_prev + i g,
  // tanh_c = tanh(c), h = o tanh_c. float runs kernel::lstm_forward_cell (Eigen's gate bits on
  // every ISA); double the same expressions on Eigen's arrays, GateMath's gates.
  void cell_forward(T* z, Index n, const T* c_prev, T* c, T* tanh_c, T* h) {
    const Index H = cfg_.hidden;
    if constexpr (std::is_same_v<T, float>) {
      kernel::lstm_forward_cell(H, n, z, c_prev, c, tanh_c, h);
    } else {
      for (Index j = 0; j < n; ++j) {
        T* col = z + j * 4 * H;
        GateMath<T>::sigmoid(col, 2 * H, act_);
        GateMath<T>::tanh(col + 2 * H, H, act_);
        GateMath<T>::sigmoid(col + 3 * H, H, act_);
      }
      const ConstMatMap<T> g(z, 4 * H, n), cp(c_prev, H, n);
      MatMap<T> cm(c, H, n), tc(tanh_c, H, n), hm(h, H, n);
      cm = g.middleRows(H, H).cwiseProduct(cp) + g.topRows(H).cwiseProduct(g.middleRows(2 * H, H));
      tc = cm;
      GateMath<T>::tanh(tanh_c, H * n, act_);
      hm = g.bottomRows(H).cwiseProduct(tc);
    }
  }
  // Scratch for GateMath: room for n values padded to whole packets.
  static Index padded(Index n) { return (n + 15) / 16 * 16; }

  LSTMConfig cfg_;
  Index wh_off_ = 0, b_off_ = 0;
  Vector<T> params_, grads_;
  // Forward cache (columns time-major): input, gates after their nonlinearity, the state
  // entering each step (after resets), c_t and tanh(c_t).
  Index batch_ = 0, steps_ = 0;
  Matrix<T> x_, gates_, h_prev_, c_prev_, c_, tanh_c_, h_;
  Vector<T> keep_;  // 1 - reset, per column
  Matrix<T> h_cur_, c_cur_;
  // Backward scratch.
  Matrix<T> dz_, dh_next_, dc_next_;
  // step_single's input, step_batch's scratch (z, c_{t-1}, tanh c), and GateMath's (double's
  // gates).
  Vector<T> x1_, zb_, cb_, tcb_, act_;
  // Backward: W_x^T and W_h^T for the input and recurrent gradients (Eigen's blocks, so that
  // they start on a cache line as the parameters do).
  Vector<T> wxt_, wht_;
};

template <class T>
LSTM<T>::LSTM(const LSTMConfig& cfg) : cfg_(cfg) {
  if (cfg.in <= 0 || cfg.hidden <= 0 || cfg.bptt_length < 0)
    throw std::invalid_argument("LSTM: in and hidden must be positive, bptt_length >= 0");
  const Index g = 4 * cfg.hidden;
  wh_off_ = g * cfg.in;
  b_off_ = wh_off_ + g * cfg.hidden;
  params_ = Vector<T>::Zero(b_off_ + g);
  grads_ = Vector<T>::Zero(params_.size());
  x1_ = Vector<T>::Zero(cfg.in);
  zb_ = Vector<T>::Zero(g);
  cb_ = Vector<T>::Zero(cfg.hidden);
  tcb_ = Vector<T>::Zero(cfg.hidden);
  act_ = Vector<T>::Zero(padded(g));
}

template <class T>
void LSTM<T>::init(rng::Generator& init_rng) {
  init_weight<T>(cfg_.init, w_x(), cfg_.gain, init_rng);
  init_weight<T>(cfg_.init, w_h(), cfg_.gain, init_rng);
  b().setZero();
  b().segment(cfg_.hidden, cfg_.hidden).setConstant(static_cast<T>(cfg_.forget_bias));
}

template <class T>
void LSTM<T>::copy_params_from(const LSTM& src) {
  if (src.cfg_.in != cfg_.in || src.cfg_.hidden != cfg_.hidden)
    throw std::invalid_argument("LSTM: networks differ in shape");
  params_ = src.params_;
}

template <class T>
const Matrix<T>& LSTM<T>::forward(const MatIn<T>& x, Index batch, const MatIn<T>& h0,
                                  const MatIn<T>& c0, std::span<const std::uint8_t> resets) {
  const Index H = cfg_.hidden, B = batch;
  if (B <= 0 || x.rows() != cfg_.in || x.cols() % B != 0)
    throw std::invalid_argument("LSTM::forward: X must be in x (T * batch)");
  if (h0.rows() != H || h0.cols() != B || c0.rows() != H || c0.cols() != B)
    throw std::invalid_argument("LSTM::forward: h0 and c0 must be hidden x batch");
  if (!resets.empty() && static_cast<Index>(resets.size()) != x.cols())
    throw std::invalid_argument("LSTM::forward: resets must have T * batch entries");
  batch_ = B;
  steps_ = x.cols() / B;
  const Index n = x.cols();
  x_ = x;
  keep_.resize(n);
  for (Index j = 0; j < n; ++j)
    keep_[j] = resets.empty() || resets[static_cast<std::size_t>(j)] == 0 ? T(1) : T(0);
  // Input projections of every step in one product, z = b + W_x x (bias first, then the terms
  // in order); the recurrence adds the W_h h_{t-1} terms per step.
  const Index G = 4 * H;
  gates_.resize(G, n);
  kernel::gemm(G, n, cfg_.in, params_.data(), G, x_.data(), 1, cfg_.in, gates_.data(), G,
               kernel::GemmInit::bias, params_.data() + b_off_);
  h_prev_.resize(H, n);
  c_prev_.resize(H, n);
  c_.resize(H, n);
  tanh_c_.resize(H, n);
  h_.resize(H, n);
  h_cur_ = h0;
  c_cur_ = c0;
  for (Index t = 0; t < steps_; ++t) {
    const Index j = t * B;
    // The state entering step t: the previous step's (h0, c0 at t = 0), times 1 - reset.
    const T* h_in = t == 0 ? h_cur_.data() : h_.data() + (j - B) * H;
    const T* c_in = t == 0 ? c_cur_.data() : c_.data() + (j - B) * H;
    T* hp = h_prev_.data() + j * H;
    T* cp = c_prev_.data() + j * H;
    for (Index q = 0; q < B; ++q) {
      const T k = keep_[j + q];
      for (Index i = q * H; i < (q + 1) * H; ++i) hp[i] = h_in[i] * k, cp[i] = c_in[i] * k;
    }
    kernel::gemm(G, B, H, params_.data() + wh_off_, G, hp, 1, H, gates_.data() + j * G, G,
                 kernel::GemmInit::accumulate);
    cell_forward(gates_.data() + j * G, B, cp, c_.data() + j * H, tanh_c_.data() + j * H,
                 h_.data() + j * H);
  }
  if (steps_ > 0) {
    h_cur_ = h_.middleCols(n - B, B);
    c_cur_ = c_.middleCols(n - B, B);
  }
  return h_;
}

template <class T>
void LSTM<T>::backward(const MatIn<T>& dh, Matrix<T>* dx, Matrix<T>* dh0, Matrix<T>* dc0) {
  const Index H = cfg_.hidden, B = batch_, K = cfg_.bptt_length;
  if (dh.rows() != H || dh.cols() != steps_ * B)
    throw std::invalid_argument("LSTM::backward: dH shape does not match the last forward");
  const Index G = 4 * H, N = steps_ * B;
  dz_.resize(G, N);
  wht_.resize(H * G);
  kernel::transpose(G, H, params_.data() + wh_off_, G, wht_.data());  // W_h^T, H x 4H
  dh_next_.setZero(H, B);
  dc_next_.setZero(H, B);
  for (Index t = steps_ - 1; t >= 0; --t) {
    const Index j = t * B;
    // dz of step t; dc_next becomes the gradient into c_{t-1} (zero where it was reset).
    kernel::lstm_backward_cell(H, B, gates_.data() + j * G, tanh_c_.data() + j * H,
                               c_prev_.data() + j * H, dh.data() + j * dh.outerStride(),
                               dh.outerStride(), dh_next_.data(), dc_next_.data(),
                               keep_.data() + j, dz_.data() + j * G);
    const bool boundary = t == 0 || (K > 0 && t % K == 0);
    if (boundary && !(t == 0 && (dh0 || dc0))) {
      dh_next_.setZero();
      dc_next_.setZero();
      continue;
    }
    // Gradient into the state entering step t; zero where that state was reset.
    kernel::gemm(H, B, G, wht_.data(), H, dz_.data() + j * G, 1, G, dh_next_.data(), H,
                 kernel::GemmInit::zero);
    for (Index q = 0; q < B; ++q) {
      const T k = keep_[j + q];
      for (Index i = q * H; i < (q + 1) * H; ++i) dh_next_.data()[i] *= k;
    }
    if (t == 0) {
      if (dh0) *dh0 = dh_next_;
      if (dc0) *dc0 = dc_next_;
    }
  }
  // dW_x += dz X^T, dW_h += dz H_prev^T, db += row sums of dz: each element summed over the
  // columns (time-major) in order. The sum is cut into chunks of columns, each accumulating
  // onto the last (the same additions in the same order: storing and reloading a partial sum
  // is exact), so that a chunk of dz stays in cache across the output columns.
  constexpr Index kChunk = 64;
  T* dwx = grads_.data();
  T* dwh = grads_.data() + wh_off_;
  T* db = grads_.data() + b_off_;
  const T* ones = kernel::ones<T>(kChunk);
  for (Index p0 = 0; p0 < N; p0 += kChunk) {
    const Index kc = std::min(kChunk, N - p0);
    const T* dzc = dz_.data() + p0 * G;
    kernel::gemm(G, cfg_.in, kc, dzc, G, x_.data() + p0 * cfg_.in, cfg_.in, 1, dwx, G,
                 kernel::GemmInit::accumulate);
    kernel::gemm(G, H, kc, dzc, G, h_prev_.data() + p0 * H, H, 1, dwh, G,
                 kernel::GemmInit::accumulate);
    kernel::gemm(G, 1, kc, dzc, G, ones, 1, kc, db, G, kernel::GemmInit::accumulate);
  }
  if (dx) {
    wxt_.resize(cfg_.in * G);
    kernel::transpose(G, cfg_.in, params_.data(), G, wxt_.data());  // W_x^T, in x 4H
    dx->resize(cfg_.in, N);
    kernel::gemm(cfg_.in, N, G, wxt_.data(), cfg_.in, dz_.data(), 1, G, dx->data(), cfg_.in,
                 kernel::GemmInit::zero);
  }
}

template <class T>
template <class U>
void LSTM<T>::step_single(std::span<const U> x, Eigen::Ref<Vector<T>> h, Eigen::Ref<Vector<T>> c) {
  const Index H = cfg_.hidden;
  if (static_cast<Index>(x.size()) != cfg_.in || h.size() != H || c.size() != H)
    throw std::invalid_argument("LSTM::step_single: wrong input or state size");
  for (Index i = 0; i < cfg_.in; ++i) x1_[i] = static_cast<T>(x[static_cast<std::size_t>(i)]);
  step_batch(x1_.data(), 1, h.data(), c.data());
}

template <class T>
void LSTM<T>::step_batch(const T* x, Index n, T* h, T* c) {
  const Index H = cfg_.hidden, G = 4 * H;
  if (zb_.size() < G * n) zb_.resize(G * n);
  if (cb_.size() < H * n) cb_.resize(H * n), tcb_.resize(H * n);
  // forward()'s arithmetic for each column: b + W_x x, then the W_h h terms, then the cell.
  kernel::gemm(G, n, cfg_.in, params_.data(), G, x, 1, cfg_.in, zb_.data(), G,
               kernel::GemmInit::bias, params_.data() + b_off_);
  kernel::gemm(G, n, H, params_.data() + wh_off_, G, h, 1, H, zb_.data(), G,
               kernel::GemmInit::accumulate);
  std::copy(c, c + H * n, cb_.data());
  cell_forward(zb_.data(), n, cb_.data(), c, tcb_.data(), h);
}

extern template class LSTM<float>;
extern template class LSTM<double>;

}  // namespace erts::nn
