#include "components/nn/adam.hpp"

#include "components/nn/kernels.hpp"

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
  // One pass of element-wise IEEE operations at the CPU's vector width, the same bits on
  // every ISA (kernels.hpp).
  kernel::adam_update(static_cast<kernel::Idx>(params.size()), params.data(), grads.data(),
                      m_.data(), v_.data(),
                      kernel::AdamScalars<T>{b1, b2, step_size, sqrt_bc2, eps});
}

// Both sum the squares in kernel::add_squares' fixed order (eight partial sums), so the norm
// is the same bits on every ISA.
template <class T>
double global_norm(std::initializer_list<std::span<const T>> groups) {
  kernel::SquareSum s;
  for (const auto& g : groups) kernel::add_squares(s, static_cast<kernel::Idx>(g.size()), g.data());
  return std::sqrt(kernel::sum_lanes(s));
}

template <class T>
double clip_grad_norm(std::span<const std::span<T>> groups, double max_norm) {
  kernel::SquareSum s;
  for (const auto& g : groups) kernel::add_squares(s, static_cast<kernel::Idx>(g.size()), g.data());
  const double norm = std::sqrt(kernel::sum_lanes(s));
  const double coef = max_norm / (norm + 1e-6);
  if (coef < 1.0)
    for (const auto& g : groups) kernel::scale(static_cast<kernel::Idx>(g.size()), g.data(), coef);
  return norm;
}

template class Adam<float>;
template class Adam<double>;
template double global_norm<float>(std::initializer_list<std::span<const float>>);
template double global_norm<double>(std::initializer_list<std::span<const double>>);
template double clip_grad_norm<float>(std::span<const std::span<float>>, double);
template double clip_grad_norm<double>(std::span<const std::span<double>>, double);

}  // namespace erts::nn
