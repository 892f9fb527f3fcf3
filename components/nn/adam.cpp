#include "components/nn/adam.hpp"

#include <cmath>
#include <stdexcept>

namespace erts::nn {

template <class T>
void Adam<T>::step(std::span<T> params, std::span<const T> grads) {
  if (params.size() != grads.size() || static_cast<Index>(params.size()) != m_.size())
    throw std::invalid_argument("Adam::step: params, grads and optimiser sizes differ");
  ++t_;
  const double bc1 = 1.0 - std::pow(cfg_.beta1, static_cast<double>(t_));
  const double bc2 = 1.0 - std::pow(cfg_.beta2, static_cast<double>(t_));
  const T b1 = static_cast<T>(cfg_.beta1), b2 = static_cast<T>(cfg_.beta2);
  const T step_size = static_cast<T>(cfg_.lr / bc1);
  const T sqrt_bc2 = static_cast<T>(std::sqrt(bc2));
  const T eps = static_cast<T>(cfg_.eps);
  for (std::size_t i = 0; i < params.size(); ++i) {
    const Index k = static_cast<Index>(i);
    const T g = grads[i];
    m_[k] = b1 * m_[k] + (T(1) - b1) * g;
    v_[k] = b2 * v_[k] + (T(1) - b2) * g * g;
    params[i] -= step_size * m_[k] / (std::sqrt(v_[k]) / sqrt_bc2 + eps);
  }
}

template <class T>
double global_norm(std::initializer_list<std::span<const T>> groups) {
  double s = 0;
  for (const auto& g : groups)
    for (const T x : g) s += static_cast<double>(x) * static_cast<double>(x);
  return std::sqrt(s);
}

template <class T>
double clip_grad_norm(std::initializer_list<std::span<T>> groups, double max_norm) {
  double s = 0;
  for (const auto& g : groups)
    for (const T x : g) s += static_cast<double>(x) * static_cast<double>(x);
  const double norm = std::sqrt(s);
  const double coef = max_norm / (norm + 1e-6);
  if (coef < 1.0)
    for (const auto& g : groups)
      for (T& x : g) x = static_cast<T>(static_cast<double>(x) * coef);
  return norm;
}

template class Adam<float>;
template class Adam<double>;
template double global_norm<float>(std::initializer_list<std::span<const float>>);
template double global_norm<double>(std::initializer_list<std::span<const double>>);
template double clip_grad_norm<float>(std::initializer_list<std::span<float>>, double);
template double clip_grad_norm<double>(std::initializer_list<std::span<double>>, double);

}  // namespace erts::nn
