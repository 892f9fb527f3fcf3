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
  // One pass of element-wise IEEE operations: vectorised (this file is built with
  // -fno-math-errno so that sqrt becomes sqrtps, CMakeLists.txt), bit-identical to the scalar
  // loop because each lane does the same correctly rounded operations in the same order.
  T* __restrict p = params.data();
  const T* __restrict gp = grads.data();
  T* __restrict m = m_.data();
  T* __restrict v = v_.data();
  const std::size_t n = params.size();
  for (std::size_t i = 0; i < n; ++i) {
    const T g = gp[i];
    m[i] = b1 * m[i] + (T(1) - b1) * g;
    v[i] = b2 * v[i] + (T(1) - b2) * g * g;
    p[i] -= step_size * m[i] / (std::sqrt(v[i]) / sqrt_bc2 + eps);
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
