// Diagonal Gaussian policy head: actions ~ N(mean, exp(log_std)^2) per column (D x B).
// log_std is per column too, so a state-independent std is log_std.replicate(1, B) (its
// gradient is then the row sum of dlog_std), and per-state ERTS can scale std per state.
//   log p(a) = sum_d [ -0.5 ((a - mu) / sigma)^2 - log sigma - 0.5 log(2 pi) ]
//   d/dmu = (a - mu) / sigma^2,   d/dlog sigma = ((a - mu) / sigma)^2 - 1
//   H = sum_d [ 0.5 + 0.5 log(2 pi) + log sigma ],   dH/dlog sigma = 1
//
//   using G = erts::nn::Gaussian<float>;
//   G::sample(mean.col(0), log_std.col(0), explore_rng, action);   // no heap allocation
//   G::log_prob(mean, log_std, actions, logp);
//   G::backward(mean, log_std, actions, dloss_dlogp, dloss_dentropy, dmean, dlog_std);
#pragma once
#include <cmath>
#include <span>
#include <stdexcept>

#include "components/nn/tensor.hpp"
#include "envs/rng/generator.hpp"

namespace erts::nn {

template <class T>
struct Gaussian {
  static constexpr T kHalfLog2Pi = static_cast<T>(0.91893853320467274178);  // 0.5 log(2 pi)

  static void log_prob(const MatIn<T>& mean, const MatIn<T>& log_std, const MatIn<T>& actions,
                       std::span<T> logp) {
    check(mean, log_std, actions, logp.size());
    for (Index b = 0; b < mean.cols(); ++b) {
      T s = 0;
      for (Index d = 0; d < mean.rows(); ++d) {
        const T z = (actions(d, b) - mean(d, b)) * std::exp(-log_std(d, b));
        s += T(-0.5) * z * z - log_std(d, b) - kHalfLog2Pi;
      }
      logp[static_cast<std::size_t>(b)] = s;
    }
  }
  static void entropy(const MatIn<T>& log_std, std::span<T> ent) {
    if (ent.size() != static_cast<std::size_t>(log_std.cols()))
      throw std::invalid_argument("Gaussian::entropy: one entry per column");
    for (Index b = 0; b < log_std.cols(); ++b) {
      T s = 0;
      for (Index d = 0; d < log_std.rows(); ++d) s += T(0.5) + kHalfLog2Pi + log_std(d, b);
      ent[static_cast<std::size_t>(b)] = s;
    }
  }
  // Writes dL/dmean and dL/dlog_std (D x B) for dL/dlogp = dlogp and dL/dH = dent; either
  // span may be empty (no such term).
  static void backward(const MatIn<T>& mean, const MatIn<T>& log_std, const MatIn<T>& actions,
                       std::span<const T> dlogp, std::span<const T> dent, Matrix<T>& dmean,
                       Matrix<T>& dlog_std) {
    const auto B = static_cast<std::size_t>(mean.cols());
    if (!dlogp.empty()) check(mean, log_std, actions, dlogp.size());
    if (!dent.empty() && dent.size() != B)
      throw std::invalid_argument("Gaussian::backward: one entry per column");
    dmean.setZero(mean.rows(), mean.cols());
    dlog_std.setZero(mean.rows(), mean.cols());
    for (Index b = 0; b < mean.cols(); ++b) {
      const std::size_t bi = static_cast<std::size_t>(b);
      const T gl = dlogp.empty() ? T(0) : dlogp[bi];
      const T ge = dent.empty() ? T(0) : dent[bi];
      for (Index d = 0; d < mean.rows(); ++d) {
        T dm = 0, ds = ge;
        if (gl != T(0)) {
          const T inv = std::exp(-log_std(d, b));
          const T z = (actions(d, b) - mean(d, b)) * inv;
          dm = gl * z * inv;
          ds += gl * (z * z - T(1));
        }
        dmean(d, b) = dm;
        dlog_std(d, b) = ds;
      }
    }
  }
  // mean + exp(log_std) * N(0, 1) per dimension, drawn in dimension order; no allocation.
  static void sample(const VecIn<T>& mean, const VecIn<T>& log_std, rng::Generator& rng,
                     Eigen::Ref<Vector<T>> out) {
    if (log_std.size() != mean.size() || out.size() != mean.size())
      throw std::invalid_argument("Gaussian::sample: sizes differ");
    for (Index d = 0; d < mean.size(); ++d)
      out[d] = mean[d] + std::exp(log_std[d]) * static_cast<T>(rng.standard_normal());
  }

 private:
  static void check(const MatIn<T>& mean, const MatIn<T>& log_std, const MatIn<T>& actions,
                    std::size_t n) {
    if (log_std.rows() != mean.rows() || log_std.cols() != mean.cols() ||
        actions.rows() != mean.rows() || actions.cols() != mean.cols() ||
        n != static_cast<std::size_t>(mean.cols()))
      throw std::invalid_argument("Gaussian: mean, log_std, actions must be D x B, spans B");
  }
};

}  // namespace erts::nn
