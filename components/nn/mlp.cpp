#include "components/nn/mlp.hpp"

namespace erts::nn {
template class MLP<float>;
template class MLP<double>;
}  // namespace erts::nn
