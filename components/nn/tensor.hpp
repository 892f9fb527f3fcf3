// Shared vocabulary of components/nn: column-major Eigen types where one column is one sample
// (features x batch), so a single observation is a contiguous column and a batch is one GEMM.
#pragma once
#include <Eigen/Core>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace erts::nn {

using Index = Eigen::Index;
template <class T>
using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;  // column-major
template <class T>
using Vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;
template <class T>
using MatMap = Eigen::Map<Matrix<T>>;
template <class T>
using ConstMatMap = Eigen::Map<const Matrix<T>>;
template <class T>
using VecMap = Eigen::Map<Vector<T>>;
template <class T>
using ConstVecMap = Eigen::Map<const Vector<T>>;
// Inputs: any column-major matrix, map or column block binds without a copy.
template <class T>
using MatIn = Eigen::Ref<const Matrix<T>>;
template <class T>
using VecIn = Eigen::Ref<const Vector<T>>;

enum class Activation { tanh, relu };

// The manifest names of the activations, in the order `erts list` gives them.
inline std::vector<std::pair<std::string, Activation>> activation_choices() {
  return {{"relu", Activation::relu}, {"tanh", Activation::tanh}};
}

// Weight initialisation of a network's matrices (biases start at zero).
enum class Init { orthogonal, xavier_uniform };

inline Init init_from_name(std::string_view s) {
  if (s == "orthogonal") return Init::orthogonal;
  if (s == "xavier" || s == "xavier_uniform") return Init::xavier_uniform;
  throw std::invalid_argument("unknown init '" + std::string(s) + "' (orthogonal, xavier_uniform)");
}

}  // namespace erts::nn
