// Categorical policy head at temperature tau: p = softmax(logits / tau) per column of a
// logits matrix (n_actions x B). tau is the exploration temperature the temperature
// components produce; it is an input, not a trained parameter.
//   log p_a = z_a - logsumexp(z),  z = logits / tau
//   d log p_a / d logit_j = (1[j = a] - p_j) / tau
//   H = -sum_j p_j log p_j,         dH / d logit_j = -p_j (log p_j + H) / tau
//
//   using Cat = erts::nn::Categorical<float>;
//   int a = Cat::sample(logits.col(0), tau, explore_rng);    // no heap allocation
//   Cat::log_prob(logits, actions, tau, logp);                // logp: span of B
//   Cat::backward(logits, actions, tau, dloss_dlogp, dloss_dentropy, dlogits);
//   policy.backward(dlogits);
#pragma once
#include <cmath>
#include <span>
#include <stdexcept>

#include "components/nn/tensor.hpp"
#include "envs/rng/generator.hpp"

namespace erts::nn {

template <class T>
struct Categorical {
  // log softmax(logits / tau) of one column, written to out (same size).
  static void log_probs(const VecIn<T>& logits, T tau, Eigen::Ref<Vector<T>> out) {
    check_tau(tau);
    const T m = logits.maxCoeff();
    out = (logits.array() - m) / tau;
    const T lse = std::log(out.array().exp().sum());
    out.array() -= lse;
  }
  // softmax(logits / tau) of one column.
  static void probs(const VecIn<T>& logits, T tau, Eigen::Ref<Vector<T>> out) {
    log_probs(logits, tau, out);
    out = out.array().exp().matrix();
  }
  // log p(actions[b]) for every column b.
  static void log_prob(const MatIn<T>& logits, std::span<const int> actions, T tau,
                       std::span<T> logp) {
    check_batch(logits, actions.size(), logp.size());
    for (Index b = 0; b < logits.cols(); ++b) {
      const int a = action_at(logits, actions, b);
      const auto col = logits.col(b);
      logp[static_cast<std::size_t>(b)] = (col[a] - col.maxCoeff()) / tau - shifted_lse(col, tau);
    }
  }
  // Entropy of every column's distribution, in nats.
  static void entropy(const MatIn<T>& logits, T tau, std::span<T> ent) {
    check_batch(logits, ent.size(), ent.size());
    for (Index b = 0; b < logits.cols(); ++b) {
      const auto col = logits.col(b);
      const T m = col.maxCoeff(), lse = shifted_lse(col, tau);
      T h = 0;
      for (Index j = 0; j < col.size(); ++j) {
        const T lp = (col[j] - m) / tau - lse;
        h -= std::exp(lp) * lp;
      }
      ent[static_cast<std::size_t>(b)] = h;
    }
  }
  // dL/dlogits (written, n_actions x B) for a loss L with dL/dlogp[b] = dlogp[b] and
  // dL/dH[b] = dent[b]; either span may be empty (no such term).
  static void backward(const MatIn<T>& logits, std::span<const int> actions, T tau,
                       std::span<const T> dlogp, std::span<const T> dent, Matrix<T>& dlogits) {
    check_tau(tau);
    const auto B = static_cast<std::size_t>(logits.cols());
    if ((!dlogp.empty() && (dlogp.size() != B || actions.size() != B)) ||
        (!dent.empty() && dent.size() != B))
      throw std::invalid_argument("Categorical::backward: spans must have one entry per column");
    dlogits.resize(logits.rows(), logits.cols());
    for (Index b = 0; b < logits.cols(); ++b) {
      const auto col = logits.col(b);
      const T m = col.maxCoeff(), lse = shifted_lse(col, tau);
      T h = 0;
      for (Index j = 0; j < col.size(); ++j) {
        const T lp = (col[j] - m) / tau - lse;
        const T p = std::exp(lp);
        dlogits(j, b) = lp;  // keep log p_j for the entropy term below
        h -= p * lp;
      }
      const std::size_t bi = static_cast<std::size_t>(b);
      const T gl = dlogp.empty() ? T(0) : dlogp[bi];
      const T ge = dent.empty() ? T(0) : dent[bi];
      const int a = dlogp.empty() ? -1 : action_at(logits, actions, b);
      for (Index j = 0; j < col.size(); ++j) {
        const T lp = dlogits(j, b), p = std::exp(lp);
        T g = gl * ((j == a ? T(1) : T(0)) - p) - ge * p * (lp + h);
        dlogits(j, b) = g / tau;
      }
    }
  }
  // Inverse-CDF draw from softmax(logits / tau) with one uniform from rng; no allocation.
  static int sample(const VecIn<T>& logits, T tau, rng::Generator& rng) {
    check_tau(tau);
    const T m = logits.maxCoeff();
    T total = 0;
    for (Index j = 0; j < logits.size(); ++j) total += std::exp((logits[j] - m) / tau);
    const T u = static_cast<T>(rng.random()) * total;
    T cum = 0;
    for (Index j = 0; j < logits.size(); ++j) {
      cum += std::exp((logits[j] - m) / tau);
      if (u < cum) return static_cast<int>(j);
    }
    return static_cast<int>(logits.size() - 1);  // u rounded up to total
  }
  // Greedy action (the first maximum, as numpy's argmax).
  static int argmax(const VecIn<T>& logits) {
    Index i = 0;
    logits.maxCoeff(&i);
    return static_cast<int>(i);
  }

 private:
  static void check_tau(T tau) {
    if (!(tau > T(0))) throw std::invalid_argument("Categorical: tau must be > 0");
  }
  static void check_batch(const MatIn<T>& logits, std::size_t n1, std::size_t n2) {
    if (n1 != static_cast<std::size_t>(logits.cols()) || n2 != n1)
      throw std::invalid_argument("Categorical: spans must have one entry per logits column");
  }
  static int action_at(const MatIn<T>& logits, std::span<const int> actions, Index b) {
    const int a = actions[static_cast<std::size_t>(b)];
    if (a < 0 || a >= logits.rows()) throw std::out_of_range("Categorical: action out of range");
    return a;
  }
  // logsumexp((col - max) / tau)
  template <class Col>
  static T shifted_lse(const Col& col, T tau) {
    check_tau(tau);
    return std::log(((col.array() - col.maxCoeff()) / tau).exp().sum());
  }
};

}  // namespace erts::nn
