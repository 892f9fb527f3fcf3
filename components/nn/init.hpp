// Weight initialisers. All randomness comes from the caller's stream (docs/architecture.md, Determinism rules:
// the initial-parameter stream depends on the trial seed alone), drawn in a fixed order.
#pragma once
#include "components/nn/tensor.hpp"
#include "envs/rng/generator.hpp"

namespace erts::nn {

// torch.nn.init.orthogonal_ (Saxe et al. 2014): QR of a Gaussian (max(r,c) x min(r,c)) matrix,
// Q's columns sign-fixed by diag(R), transposed when rows < cols, scaled by gain. The
// Gaussians are drawn row-major over the (rows x cols) shape, as torch fills its tensor.
template <class T>
void orthogonal_init(Eigen::Ref<Matrix<T>> w, double gain, rng::Generator& rng);

// torch.nn.init.xavier_uniform_ (Glorot & Bengio 2010): U(-a, a),
// a = gain * sqrt(6 / (fan_in + fan_out)), fan_in = cols, fan_out = rows; drawn row-major.
template <class T>
void xavier_uniform_init(Eigen::Ref<Matrix<T>> w, double gain, rng::Generator& rng);

template <class T>
void init_weight(Init kind, Eigen::Ref<Matrix<T>> w, double gain, rng::Generator& rng) {
  if (kind == Init::orthogonal)
    orthogonal_init<T>(w, gain, rng);
  else
    xavier_uniform_init<T>(w, gain, rng);
}

}  // namespace erts::nn
