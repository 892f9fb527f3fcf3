// components/nn: the neural-network core on Eigen 3.4. Include this header for all of it.
//
//   Linear<T>, MLP<T> (mlp.hpp)       affine layer; width x depth tanh/relu MLP, flat params,
//                                     batch forward/backward, forward_single (no heap),
//                                     copy_params_from / polyak_update for target networks
//   LSTM<T> (lstm.hpp)                sequences with truncated BPTT (bptt_length) and resets
//   Categorical<T> (categorical.hpp)  softmax(logits / tau): log_prob, entropy, backward, sample
//   Gaussian<T> (gaussian.hpp)        diagonal Gaussian: log_prob, entropy, backward, sample
//   Adam<T>, clip_grad_norm (adam.hpp)
//   orthogonal_init, xavier_uniform_init (init.hpp)
//   CheckpointWriter / CheckpointReader (checkpoint.hpp)
// Layout everywhere: one column per sample (features x batch), column-major.
// Gradients accumulate into grads() until zero_grad(); randomness only from caller streams.
//
// DQN step, for instance:
//   nn::MLP<nn::Real> q({.in = 4, .out = 2, .width = 64, .depth = 2,
//                        .activation = nn::Activation::relu}, init_rng), target = q;
//   nn::Adam<nn::Real> adam(q.param_count(), {.lr = 1e-3});
//   int a = nn::Categorical<nn::Real>::argmax(q.forward_single(std::span<const float>(obs)));
//   const auto& qs = q.forward(obs_batch);            // 2 x 64
//   dq.setZero(2, 64); dq(a_b, b) = huber'(qs(a_b, b) - y_b) / 64 for each b
//   q.zero_grad(); q.backward(dq); nn::clip_grad_norm<nn::Real>(q.grads(), 10.0);
//   adam.step(q.params(), q.grads());  if (step % 500 == 0) target.copy_params_from(q);
//
// Training scalar: float (nn::Real), chosen by measurement (bench/nn_bench.cpp, AMD EPYC 2 cores,
// default Release flags = SSE2 only, CPU time):
//   MLP 4-64-64-2, batch 64, forward+backward: float 0.95 us/sample (relu) / 0.99 (tanh);
//     double 1.76 (relu) / 3.76 (tanh). GEMMs alone: float 0.81, double 2.0 us/sample.
//   LSTM 128 (input 4, 16 x 32 steps): float 15.2 us per sample-step, double 37.0.
//   Per-step forward_single (64x64 relu): float 0.40 us, double 0.65 us.
// float is about 2x faster (4 SSE lanes instead of 2) and Eigen 3.4 vectorises tanh and the
// logistic only for float (double tanh MLPs are ~3.8x slower). Both are equally
// deterministic (fixed summation order, no threads, no FMA contraction), and float32 is what
// the paper's PyTorch baselines train in. Every class is a template on the scalar, and the
// gradient checks instantiate double.
#pragma once

#include "components/nn/adam.hpp"
#include "components/nn/categorical.hpp"
#include "components/nn/checkpoint.hpp"
#include "components/nn/gaussian.hpp"
#include "components/nn/init.hpp"
#include "components/nn/linear.hpp"
#include "components/nn/lstm.hpp"
#include "components/nn/mlp.hpp"
#include "components/nn/tensor.hpp"

namespace erts::nn {
using Real = float;  // the training scalar; see the measurement above
}  // namespace erts::nn
