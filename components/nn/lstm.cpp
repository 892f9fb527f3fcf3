#include "components/nn/lstm.hpp"

namespace erts::nn {
template class LSTM<float>;
template class LSTM<double>;
}  // namespace erts::nn
