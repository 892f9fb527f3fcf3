// See kernels.hpp for the arithmetic every variant performs. Built with -ffp-contract=off (see
// CMakeLists.txt): a contracted multiply-add would round once where the scalar order rounds
// twice.
#include "components/nn/kernels.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

namespace erts::nn::kernel {
namespace {

#define ERTS_INLINE inline __attribute__((always_inline))

// A register block of MR vectors of rows (MR * L rows) by NC columns of C.
template <class T, int VB, int MR, int NC>
ERTS_INLINE void block(Idx i, Idx j, Idx k, const T* a, Idx lda, const T* b, Idx b_rs, Idx b_cs,
                       T* c, Idx ldc, GemmInit init, const T* bias) {
  typedef T V __attribute__((vector_size(VB)));
  constexpr Idx L = VB / static_cast<int>(sizeof(T));
  V acc[MR][NC];
  for (int r = 0; r < MR; ++r) {
    V v{};
    if (init == GemmInit::bias) __builtin_memcpy(&v, bias + i + r * L, sizeof(V));
    for (int q = 0; q < NC; ++q) {
      if (init == GemmInit::accumulate)
        __builtin_memcpy(&acc[r][q], c + i + r * L + (j + q) * ldc, sizeof(V));
      else
        acc[r][q] = v;
    }
  }
  for (Idx p = 0; p < k; ++p) {
    V av[MR];
    for (int r = 0; r < MR; ++r) __builtin_memcpy(&av[r], a + i + r * L + p * lda, sizeof(V));
    for (int q = 0; q < NC; ++q) {
      const T bv = b[p * b_rs + (j + q) * b_cs];
      for (int r = 0; r < MR; ++r) acc[r][q] = acc[r][q] + av[r] * bv;
    }
  }
  for (int r = 0; r < MR; ++r)
    for (int q = 0; q < NC; ++q)
      __builtin_memcpy(c + i + r * L + (j + q) * ldc, &acc[r][q], sizeof(V));
}

// Rows left over after the vector blocks, one at a time, the same arithmetic in scalars.
template <class T, int NC>
ERTS_INLINE void rows_scalar(Idx i0, Idx m, Idx j, Idx k, const T* a, Idx lda, const T* b,
                             Idx b_rs, Idx b_cs, T* c, Idx ldc, GemmInit init, const T* bias) {
  for (Idx i = i0; i < m; ++i) {
    T acc[NC];
    for (int q = 0; q < NC; ++q)
      acc[q] = init == GemmInit::zero         ? T(0)
               : init == GemmInit::bias       ? bias[i]
                                              : c[i + (j + q) * ldc];
    for (Idx p = 0; p < k; ++p)
      for (int q = 0; q < NC; ++q) acc[q] = acc[q] + a[i + p * lda] * b[p * b_rs + (j + q) * b_cs];
    for (int q = 0; q < NC; ++q) c[i + (j + q) * ldc] = acc[q];
  }
}

// Row vectors per register block of NC columns: the MR x NC accumulators plus the MR loaded
// vectors must fit the register file (32 vector registers with AVX-512, 16 below it), and there
// must be enough independent accumulators (at least 8) to hide the add's latency. A narrow
// product (the recurrences' W_h h at a few sequences) is bound by reading A, so its columns go
// through A together, not one pass per column.
template <int VB, int NC>
constexpr int kRowVectors = VB == 64 ? (NC >= 4 ? 4 : 8) : (NC >= 4 ? 2 : NC == 1 ? 6 : 4);

template <class T, int VB, int NC>
ERTS_INLINE void panel(Idx m, Idx j, Idx k, const T* a, Idx lda, const T* b, Idx b_rs, Idx b_cs,
                       T* c, Idx ldc, GemmInit init, const T* bias) {
  constexpr Idx L = VB / static_cast<int>(sizeof(T));
  constexpr int MR = kRowVectors<VB, NC>;
  Idx i = 0;
  for (; i + MR * L <= m; i += MR * L)
    block<T, VB, MR, NC>(i, j, k, a, lda, b, b_rs, b_cs, c, ldc, init, bias);
  for (; i + L <= m; i += L) block<T, VB, 1, NC>(i, j, k, a, lda, b, b_rs, b_cs, c, ldc, init, bias);
  if constexpr (VB > 16) {
    // the last rows of a wide build: one SSE-width vector at a time before scalars
    constexpr Idx L16 = 16 / static_cast<int>(sizeof(T));
    for (; i + L16 <= m; i += L16)
      block<T, 16, 1, NC>(i, j, k, a, lda, b, b_rs, b_cs, c, ldc, init, bias);
  }
  rows_scalar<T, NC>(i, m, j, k, a, lda, b, b_rs, b_cs, c, ldc, init, bias);
}

// Columns four at a time, then the two or three left over in one panel.
template <class T, int VB>
ERTS_INLINE void gemm_impl(Idx m, Idx n, Idx k, const T* a, Idx lda, const T* b, Idx b_rs,
                           Idx b_cs, T* c, Idx ldc, GemmInit init, const T* bias) {
  Idx j = 0;
  for (; j + 4 <= n; j += 4) panel<T, VB, 4>(m, j, k, a, lda, b, b_rs, b_cs, c, ldc, init, bias);
  switch (n - j) {
    case 3: panel<T, VB, 3>(m, j, k, a, lda, b, b_rs, b_cs, c, ldc, init, bias); break;
    case 2: panel<T, VB, 2>(m, j, k, a, lda, b, b_rs, b_cs, c, ldc, init, bias); break;
    case 1: panel<T, VB, 1>(m, j, k, a, lda, b, b_rs, b_cs, c, ldc, init, bias); break;
    default: break;
  }
}


// The element-wise kernels: plain loops, vectorised by the compiler at each variant's width.
// Lanes run over independent elements, so each element's arithmetic is the scalar loop's.
template <class T>
ERTS_INLINE void relu_backward_impl(Idx n, T* __restrict d, const T* __restrict a) {
  for (Idx i = 0; i < n; ++i) d[i] = d[i] * (a[i] > T(0) ? T(1) : T(0));
}

// Eigen 3.4's generic_fast_tanh_float without FMA (Eigen/src/Core/MathFunctionsImpl.h), term by
// term: pmin(a, c) is _mm_min_ps(c, a), i.e. c < a ? c : a (a NaN passes through); pmadd(a, b,
// c) is a * b + c, two roundings; the select is bitwise.
ERTS_INLINE float tanh_eigen(float a) {
  constexpr float clamp = 7.90531110763549805f;
  const float lo = clamp < a ? clamp : a;
  const float x = -clamp > lo ? -clamp : lo;
  const bool tiny = std::fabs(a) < 0.0004f;
  const float x2 = x * x;
  float p = x2 * -2.76076847742355e-16f + 2.00018790482477e-13f;
  p = x2 * p + -8.60467152213735e-11f;
  p = x2 * p + 5.12229709037114e-08f;
  p = x2 * p + 1.48572235717979e-05f;
  p = x2 * p + 6.37261928875436e-04f;
  p = x2 * p + 4.89352455891786e-03f;
  p = x * p;
  float q = x2 * 1.19825839466702e-06f + 1.18534705686654e-04f;
  q = x2 * q + 2.26843463243900e-03f;
  q = x2 * q + 4.89352518554385e-03f;
  return tiny ? x : p / q;
}

ERTS_INLINE void tanh_impl(Idx n, float* __restrict x) {
  for (Idx i = 0; i < n; ++i) x[i] = tanh_eigen(x[i]);
}

template <class T>
ERTS_INLINE void add_squares_impl(SquareSum& s, Idx n, const T* __restrict x) {
  double l[8];
  for (int q = 0; q < 8; ++q) l[q] = s.lanes[q];
  Idx i = 0;
  for (; i + 8 <= n; i += 8)
    for (int q = 0; q < 8; ++q) {
      const double v = static_cast<double>(x[i + q]);
      l[q] = l[q] + v * v;
    }
  for (int q = 0; i < n; ++i, ++q) {
    const double v = static_cast<double>(x[i]);
    l[q] = l[q] + v * v;
  }
  for (int q = 0; q < 8; ++q) s.lanes[q] = l[q];
}

template <class T>
ERTS_INLINE void scale_impl(Idx n, T* __restrict x, double coef) {
  for (Idx i = 0; i < n; ++i) x[i] = static_cast<T>(static_cast<double>(x[i]) * coef);
}

template <class T>
ERTS_INLINE void adam_impl(Idx n, T* __restrict p, const T* __restrict g, T* __restrict m,
                           T* __restrict v, const AdamScalars<T>& c) {
  const T b1 = c.b1, b2 = c.b2, step = c.step_size, sbc2 = c.sqrt_bc2, eps = c.eps;
  for (Idx i = 0; i < n; ++i) {
    const T gi = g[i];
    m[i] = b1 * m[i] + (T(1) - b1) * gi;
    v[i] = b2 * v[i] + (T(1) - b2) * gi * gi;
    p[i] -= step * m[i] / (std::sqrt(v[i]) / sbc2 + eps);
  }
}

// Each kernel built three times: for SSE2 (the baseline), AVX2 and AVX-512; VB is the width in
// bytes of the gemm's explicit vectors, the element-wise loops are vectorised by the compiler.
#define ERTS_VARIANTS(SUFFIX, ATTR, VB)                                                       \
  template <class T>                                                                        \
  ATTR void gemm_##SUFFIX(Idx m, Idx n, Idx k, const T* a, Idx lda, const T* b, Idx b_rs,   \
                          Idx b_cs, T* c, Idx ldc, GemmInit init, const T* bias) {          \
    gemm_impl<T, VB>(m, n, k, a, lda, b, b_rs, b_cs, c, ldc, init, bias);                   \
  }                                                                                         \
  template <class T>                                                                        \
  ATTR void relu_backward_##SUFFIX(Idx n, T* d, const T* a) {                               \
    relu_backward_impl<T>(n, d, a);                                                         \
  }                                                                                         \
  template <class T>                                                                        \
  ATTR void add_squares_##SUFFIX(SquareSum& s, Idx n, const T* x) {                         \
    add_squares_impl<T>(s, n, x);                                                           \
  }                                                                                         \
  template <class T>                                                                        \
  ATTR void scale_##SUFFIX(Idx n, T* x, double coef) {                                      \
    scale_impl<T>(n, x, coef);                                                              \
  }                                                                                         \
  template <class T>                                                                        \
  ATTR void adam_##SUFFIX(Idx n, T* p, const T* g, T* m, T* v, const AdamScalars<T>& c) {   \
    adam_impl<T>(n, p, g, m, v, c);                                                         \
  }                                                                                         \
  template <class T>                                                                        \
  ATTR void tanh_##SUFFIX(Idx n, T* x) {                                                    \
    tanh_impl(n, x);                                                                        \
  }
ERTS_VARIANTS(sse2, , 16)
ERTS_VARIANTS(avx2, __attribute__((target("avx2"))), 32)
ERTS_VARIANTS(avx512, __attribute__((target("avx512f,prefer-vector-width=512"))), 64)
#undef ERTS_VARIANTS

Isa widest_isa() {
  for (Isa isa : {Isa::avx512, Isa::avx2})
    if (isa_supported(isa)) return isa;
  return Isa::sse2;
}

// The widest ISA, or the one ERTS_NN_ISA names (sse2, avx2, avx512f) when this CPU has it: to
// time the variants, or to show that a machine without AVX-512 gets the same digests. A name
// that is unknown or unsupported is reported once on stderr and the widest is used.
Isa best_isa() {
  const Isa widest = widest_isa();
  const char* env = std::getenv("ERTS_NN_ISA");
  if (!env || !*env) return widest;
  for (Isa isa : {Isa::sse2, Isa::avx2, Isa::avx512})
    if (isa_name(isa) == env) {
      if (isa_supported(isa)) return isa;
      std::fprintf(stderr, "erts: ERTS_NN_ISA=%s: this CPU does not support it; using %s\n", env,
                   std::string(isa_name(widest)).c_str());
      return widest;
    }
  std::fprintf(stderr, "erts: ERTS_NN_ISA=%s: expected sse2, avx2 or avx512f; using %s\n", env,
               std::string(isa_name(widest)).c_str());
  return widest;
}

std::atomic<Isa>& isa_slot() {
  static std::atomic<Isa> isa{best_isa()};
  return isa;
}

// Blocks of 8 x 8 so that both sides stay in L1 lines.
template <class T>
void transpose_impl(Idx rows, Idx cols, const T* a, Idx lda, T* out) {
  constexpr Idx kB = 8;
  for (Idx j0 = 0; j0 < cols; j0 += kB)
    for (Idx i0 = 0; i0 < rows; i0 += kB) {
      const Idx j1 = std::min(cols, j0 + kB), i1 = std::min(rows, i0 + kB);
      for (Idx j = j0; j < j1; ++j)
        for (Idx i = i0; i < i1; ++i) out[j + i * cols] = a[i + j * lda];
    }
}

#define ERTS_DISPATCH(FN, ...)                                     \
  switch (isa_slot().load(std::memory_order_relaxed)) {            \
    case Isa::avx512: return FN##_avx512<T>(__VA_ARGS__);          \
    case Isa::avx2: return FN##_avx2<T>(__VA_ARGS__);              \
    case Isa::sse2: return FN##_sse2<T>(__VA_ARGS__);              \
  }

template <class T>
void gemm_d(Idx m, Idx n, Idx k, const T* a, Idx lda, const T* b, Idx b_rs, Idx b_cs, T* c,
            Idx ldc, GemmInit init, const T* bias) {
  if (m <= 0 || n <= 0) return;
  ERTS_DISPATCH(gemm, m, n, k, a, lda, b, b_rs, b_cs, c, ldc, init, bias)
}
template <class T>
void relu_backward_d(Idx n, T* d, const T* a) { ERTS_DISPATCH(relu_backward, n, d, a) }
template <class T>
void add_squares_d(SquareSum& s, Idx n, const T* x) { ERTS_DISPATCH(add_squares, s, n, x) }
template <class T>
void scale_d(Idx n, T* x, double coef) { ERTS_DISPATCH(scale, n, x, coef) }
template <class T>
void adam_d(Idx n, T* p, const T* g, T* m, T* v, const AdamScalars<T>& c) {
  ERTS_DISPATCH(adam, n, p, g, m, v, c)
}
template <class T>
void tanh_d(Idx n, T* x) { ERTS_DISPATCH(tanh, n, x) }
#undef ERTS_DISPATCH

}  // namespace

void relu_backward(Idx n, float* d, const float* a) { relu_backward_d(n, d, a); }
void tanh(Idx n, float* x) { tanh_d(n, x); }
void relu_backward(Idx n, double* d, const double* a) { relu_backward_d(n, d, a); }
void add_squares(SquareSum& s, Idx n, const float* x) { add_squares_d(s, n, x); }
void add_squares(SquareSum& s, Idx n, const double* x) { add_squares_d(s, n, x); }
double sum_lanes(const SquareSum& s) {
  const double* l = s.lanes;
  return ((l[0] + l[1]) + (l[2] + l[3])) + ((l[4] + l[5]) + (l[6] + l[7]));
}
void scale(Idx n, float* x, double coef) { scale_d(n, x, coef); }
void scale(Idx n, double* x, double coef) { scale_d(n, x, coef); }
void adam_update(Idx n, float* p, const float* g, float* m, float* v,
                 const AdamScalars<float>& c) {
  adam_d(n, p, g, m, v, c);
}
void adam_update(Idx n, double* p, const double* g, double* m, double* v,
                 const AdamScalars<double>& c) {
  adam_d(n, p, g, m, v, c);
}

void transpose(Idx rows, Idx cols, const float* a, Idx lda, float* out) {
  transpose_impl(rows, cols, a, lda, out);
}
void transpose(Idx rows, Idx cols, const double* a, Idx lda, double* out) {
  transpose_impl(rows, cols, a, lda, out);
}

template <class T>
const T* ones(Idx n) {
  thread_local std::vector<T> v;
  if (static_cast<Idx>(v.size()) < n) v.assign(static_cast<std::size_t>(n), T(1));
  return v.data();
}
template const float* ones<float>(Idx);
template const double* ones<double>(Idx);

void gemm(Idx m, Idx n, Idx k, const float* a, Idx lda, const float* b, Idx b_rs, Idx b_cs,
          float* c, Idx ldc, GemmInit init, const float* bias) {
  gemm_d<float>(m, n, k, a, lda, b, b_rs, b_cs, c, ldc, init, bias);
}
void gemm(Idx m, Idx n, Idx k, const double* a, Idx lda, const double* b, Idx b_rs, Idx b_cs,
          double* c, Idx ldc, GemmInit init, const double* bias) {
  gemm_d<double>(m, n, k, a, lda, b, b_rs, b_cs, c, ldc, init, bias);
}

std::string_view isa_name(Isa isa) {
  switch (isa) {
    case Isa::sse2: return "sse2";
    case Isa::avx2: return "avx2";
    case Isa::avx512: return "avx512f";
  }
  return "?";
}

bool isa_supported(Isa isa) {
  __builtin_cpu_init();
  switch (isa) {
    case Isa::sse2: return true;
    case Isa::avx2: return __builtin_cpu_supports("avx2");
    case Isa::avx512: return __builtin_cpu_supports("avx512f");
  }
  return false;
}

Isa active_isa() { return isa_slot().load(std::memory_order_relaxed); }

Isa set_isa(Isa isa) {
  if (!isa_supported(isa))
    throw std::invalid_argument("nn::kernel::set_isa: " + std::string(isa_name(isa)) +
                                " is not supported by this CPU");
  return isa_slot().exchange(isa);
}

}  // namespace erts::nn::kernel
