// The kernels of training (the affine layers' products, ReLU's backward mask, the float tanh
// and logistic, an LSTM step's element-wise work, the gradient norm, Adam's update), built for
// SSE2, AVX2 and AVX-512 and dispatched at start-up to the widest this CPU has, written so that
// their results do not depend on which one runs.
//
// The dense products are written so that their results do not depend on the
// instruction set, the batch size or the column order:
//
//   C(i, j) = init(i, j) + A(i, 0) B(0, j) + A(i, 1) B(1, j) + ... + A(i, k-1) B(k-1, j)
//
// summed left to right, one rounded multiply and one rounded add per term (no FMA: the file
// is built with -ffp-contract=off). Vector lanes run over i, the rows of one column of C, so
// every lane does exactly the scalar arithmetic above; only how many rows go at once differs
// between the SSE2, AVX2 and AVX-512 builds of the kernel, and the one this CPU supports is
// picked at start-up. A column of C is therefore the same bits whether it is computed alone
// (one observation) or inside any batch, on any x86-64 machine: the determinism contract's
// "same manifest, seed and build give the same bits" holds without giving up wide vectors.
// (Eigen's GEMM, used before, picks its kernel and blocking from the compile-time ISA, so a
// wider ISA would change its summation order.)
//
// A is column-major (lda >= m). B is addressed by strides, B(p, j) = b[p * b_rs + j * b_cs], so
// the same kernel computes W X (b_rs = 1, b_cs = ld) and dY X^T (b_rs = ld, b_cs = 1).
#pragma once
#include <cstdint>
#include <string_view>

namespace erts::nn::kernel {

using Idx = std::int64_t;

enum class GemmInit {
  zero,        // init(i, j) = 0
  accumulate,  // init(i, j) = C(i, j) as passed in
  bias,        // init(i, j) = bias[i]
};

void gemm(Idx m, Idx n, Idx k, const float* a, Idx lda, const float* b, Idx b_rs, Idx b_cs,
          float* c, Idx ldc, GemmInit init, const float* bias = nullptr);
void gemm(Idx m, Idx n, Idx k, const double* a, Idx lda, const double* b, Idx b_rs, Idx b_cs,
          double* c, Idx ldc, GemmInit init, const double* bias = nullptr);

// out (cols x rows, column-major, ld = cols) = A^T for A (rows x cols, column-major, lda).
void transpose(Idx rows, Idx cols, const float* a, Idx lda, float* out);
void transpose(Idx rows, Idx cols, const double* a, Idx lda, double* out);

// A column of n ones, valid for the thread's lifetime (grown on demand, never shrunk).
template <class T>
const T* ones(Idx n);

// delta_i *= (a_i > 0 ? 1 : 0): ReLU's derivative from its output a.
void relu_backward(Idx n, float* delta, const float* a);
void relu_backward(Idx n, double* delta, const double* a);

// x_i = tanh(x_i) as Eigen 3.4 computes it for float on this build's baseline (SSE2, no FMA):
// its rational approximation (generic_fast_tanh_float: clamped to +-7.90531110763549805, the
// odd numerator over the even denominator, x itself for |x| < 0.0004), each operation rounded
// on its own, so the same bits as `m.array().tanh()` on every ISA, only wider.
void tanh(Idx n, float* x);

// x_i = 1 / (1 + exp(-x_i)) as Eigen 3.4 computes it for float on this build's baseline
// (`m.array().logistic()`: its rational approximation, Eigen's packet exp below -9), each
// operation rounded on its own: the same bits on every ISA.
void logistic(Idx n, float* x);

// One LSTM step's element-wise work for `batch` columns (nn/lstm.hpp has the equations and the
// layout: z is 4H x batch, the gates i, f, g, o stacked; the others H x batch, contiguous).
// Forward, after the products: z -> its gates in place (logistic on i, f, o; tanh on g, both
// Eigen's bits as above), c = f c_prev + i g, tanh_c = tanh(c), h = o tanh_c.
void lstm_forward_cell(Idx hidden, Idx batch, float* z, const float* c_prev, float* c,
                       float* tanh_c, float* h);
// Backward, before the products: dht = dh + dh_next (dh's columns ldh apart),
// dc = dc_next + dht o (1 - tanh_c^2), dz = (dc g i (1 - i), dc c_prev f (1 - f),
// dc i (1 - g^2), dht tanh_c o (1 - o)), and dc_next is overwritten with dc f keep (keep: one
// 0 or 1 per column).
void lstm_backward_cell(Idx hidden, Idx batch, const float* gates, const float* tanh_c,
                        const float* c_prev, const float* dh, Idx ldh, const float* dh_next,
                        float* dc_next, const float* keep, float* dz);
void lstm_backward_cell(Idx hidden, Idx batch, const double* gates, const double* tanh_c,
                        const double* c_prev, const double* dh, Idx ldh, const double* dh_next,
                        double* dc_next, const double* keep, double* dz);

// Sum of x_i^2 in double, in a fixed order that is the same on every ISA: element i goes to
// partial sum i mod 8 (in increasing i), and the partials are added as
// ((s0 + s1) + (s2 + s3)) + ((s4 + s5) + (s6 + s7)). `lanes` carries the partials across
// calls (several spans summed as one); sum_lanes() finishes.
struct SquareSum {
  double lanes[8] = {0, 0, 0, 0, 0, 0, 0, 0};
};
void add_squares(SquareSum& s, Idx n, const float* x);
void add_squares(SquareSum& s, Idx n, const double* x);
double sum_lanes(const SquareSum& s);
// x_i = T(double(x_i) * coef)
void scale(Idx n, float* x, double coef);
void scale(Idx n, double* x, double coef);

// Adam's element-wise update, exactly
//   m = b1 m + (1 - b1) g;  v = b2 v + (1 - b2) g g;  p -= step_size m / (sqrt(v) / sqrt_bc2 + eps)
// (each operation correctly rounded, left to right, so every ISA gives the same bits).
template <class T>
struct AdamScalars {
  T b1, b2, step_size, sqrt_bc2, eps;
};
void adam_update(Idx n, float* p, const float* g, float* m, float* v, const AdamScalars<float>& c);
void adam_update(Idx n, double* p, const double* g, double* m, double* v,
                 const AdamScalars<double>& c);

// The instruction sets the kernel is built for, widest last. `active` is the one in use: the
// widest this CPU has, or the one the environment variable ERTS_NN_ISA names (sse2, avx2,
// avx512f), e.g. `ERTS_NN_ISA=sse2 erts run ...` to see a machine without AVX-512's speed (the
// results are the same bits).
enum class Isa { sse2, avx2, avx512 };
std::string_view isa_name(Isa isa);
bool isa_supported(Isa isa);  // by this CPU
Isa active_isa();
// Tests and benchmarks: use `isa` from now on (it must be supported). Returns the previous.
Isa set_isa(Isa isa);

}  // namespace erts::nn::kernel
