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
#include <type_traits>
#include <utility>
#include <vector>

namespace erts::nn::kernel {
namespace {

#define ERTS_INLINE inline __attribute__((always_inline))
// A lambda is compiled for the default target unless it is inlined into the variant calling it
// (it does not inherit the variant's target attribute): every lambda here is forced inline.
#define ERTS_INLINE_LAMBDA __attribute__((always_inline))

// An unaligned vector load and store. Not __builtin_memcpy: in the AVX2 variants GCC's generic
// tuning copies a 32-byte memcpy in two 16-byte halves through the stack and reloads it whole,
// a failed store-to-load forward on every load (the 2-column products then ran at a third of
// SSE2's speed: measured); a load through an under-aligned vector type is one load (or two
// halves joined in registers).
template <class V, class T>
ERTS_INLINE V load_u(const T* p) {
  typedef V U __attribute__((aligned(alignof(T)), may_alias));
  return *reinterpret_cast<const U*>(p);
}
template <class V, class T>
ERTS_INLINE void store_u(T* p, const V& v) {
  typedef V U __attribute__((aligned(alignof(T)), may_alias));
  *reinterpret_cast<U*>(p) = v;
}

// A register block of MR vectors of rows (MR * L rows) by NC columns of C.
template <class T, int VB, int MR, int NC>
ERTS_INLINE void block(Idx i, Idx j, Idx k, const T* a, Idx lda, const T* b, Idx b_rs, Idx b_cs,
                       T* c, Idx ldc, GemmInit init, const T* bias) {
  typedef T V __attribute__((vector_size(VB)));
  constexpr Idx L = VB / static_cast<int>(sizeof(T));
  V acc[MR][NC];
  for (int r = 0; r < MR; ++r) {
    V v{};
    if (init == GemmInit::bias) v = load_u<V>(bias + i + r * L);
    for (int q = 0; q < NC; ++q) {
      if (init == GemmInit::accumulate)
        acc[r][q] = load_u<V>(c + i + r * L + (j + q) * ldc);
      else
        acc[r][q] = v;
    }
  }
  for (Idx p = 0; p < k; ++p) {
    V av[MR];
    for (int r = 0; r < MR; ++r) av[r] = load_u<V>(a + i + r * L + p * lda);
    for (int q = 0; q < NC; ++q) {
      const T bv = b[p * b_rs + (j + q) * b_cs];
      for (int r = 0; r < MR; ++r) acc[r][q] = acc[r][q] + av[r] * bv;
    }
  }
  for (int r = 0; r < MR; ++r)
    for (int q = 0; q < NC; ++q)
      store_u<V>(c + i + r * L + (j + q) * ldc, acc[r][q]);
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


// The element-wise kernels. Lanes run over independent elements, so each element's arithmetic
// is the scalar loop's: the squares, the scaling and Adam are plain loops the compiler
// vectorises at each variant's width; ReLU's backward, the gate functions and the LSTM cells
// are written on explicit vectors (their selects and integer steps defeat the vectoriser).

// GCC's vector of VB bytes of T, spelled out per width: an attribute on a typedef that depends
// on a template parameter can be lost when the type is passed on as a template argument.
template <class T, int VB>
struct VecOf;
template <>
struct VecOf<float, 16> { typedef float type __attribute__((vector_size(16))); };
template <>
struct VecOf<float, 32> { typedef float type __attribute__((vector_size(32))); };
template <>
struct VecOf<float, 64> { typedef float type __attribute__((vector_size(64))); };
template <>
struct VecOf<double, 16> { typedef double type __attribute__((vector_size(16))); };
template <>
struct VecOf<double, 32> { typedef double type __attribute__((vector_size(32))); };
template <>
struct VecOf<double, 64> { typedef double type __attribute__((vector_size(64))); };

// The gate functions below take a float or a GCC vector of floats (lanes independent, so a
// vector computes each lane's scalar arithmetic exactly), with these helpers for either.
template <class F>
struct LaneInt {
  using type = decltype(F{} < F{});  // a vector's comparison mask: one int32 per lane
};
template <>
struct LaneInt<float> {
  using type = std::int32_t;
};
template <class F>
using LaneInt_t = typename LaneInt<F>::type;

template <class F>
ERTS_INLINE F splat(float v) {
  if constexpr (std::is_same_v<F, float>) return v;
  else return v - F{};  // v in every lane (v - 0 is v, -0 included)
}
template <class F>
ERTS_INLINE LaneInt_t<F> truncate_to_int(F v) {  // cvttps2dq's rounding toward zero
  if constexpr (std::is_same_v<F, float>) return static_cast<std::int32_t>(v);
  else return __builtin_convertvector(v, LaneInt_t<F>);
}
template <class F>
ERTS_INLINE F int_to_float(LaneInt_t<F> v) {
  if constexpr (std::is_same_v<F, float>) return static_cast<float>(v);
  else return __builtin_convertvector(v, F);
}
template <class F>
ERTS_INLINE F abs_of(F v) {
  return __builtin_bit_cast(F, __builtin_bit_cast(LaneInt_t<F>, v) & 0x7fffffff);
}
template <class M>
ERTS_INLINE bool any_lane(const M& mask) {  // a comparison's result: a bool or a lane mask
  if constexpr (std::is_same_v<M, bool>) {
    return mask;
  } else {
    M zero{};
    return __builtin_memcmp(&mask, &zero, sizeof(M)) != 0;
  }
}
template <class F>
ERTS_INLINE F exponent_bits(LaneInt_t<F> biased) {  // 2^(biased - 127), biased in [1, 254]
  return __builtin_bit_cast(F, biased << 23);
}

// c[0] x^(N-1) + ... + c[N-1] in Horner's order, (c[0] x + c[1]) first, one rounding per
// multiply and per add: the order of the pmadd chains of Eigen's functions ported below.
template <class F, std::size_t N>
ERTS_INLINE F horner(F x, const float (&c)[N]) {
  static_assert(N >= 2);
  F p = x * c[0] + c[1];
  for (std::size_t i = 2; i < N; ++i) p = x * p + c[i];
  return p;
}

// Eigen 3.4's generic_fast_tanh_float without FMA (Eigen/src/Core/MathFunctionsImpl.h), term by
// term: pmin(a, c) is _mm_min_ps(c, a), i.e. c < a ? c : a (a NaN passes through); pmadd(a, b,
// c) is a * b + c, two roundings; the select is bitwise.
template <class F>
ERTS_INLINE F tanh_eigen(F a) {
  const F clamp = splat<F>(7.90531110763549805f);
  const F lo = clamp < a ? clamp : a;
  const F x = -clamp > lo ? -clamp : lo;
  const auto tiny = abs_of(a) < splat<F>(0.0004f);
  const F x2 = x * x;
  const F p = x * horner(x2, {-2.76076847742355e-16f, 2.00018790482477e-13f, -8.60467152213735e-11f,
                              5.12229709037114e-08f, 1.48572235717979e-05f, 6.37261928875436e-04f,
                              4.89352455891786e-03f});
  const F q = horner(x2, {1.19825839466702e-06f, 1.18534705686654e-04f, 2.26843463243900e-03f,
                          4.89352518554385e-03f});
  const F r = p / q;
  return tiny ? x : r;
}

// Eigen 3.4's float logistic without FMA (scalar_logistic_op<float>::packetOp,
// Eigen/src/Core/functors/UnaryFunctors.h), lane by lane. From -9 up: its rational
// approximation on min(x, 15.6437711715698242) (the cut-off of a build without FMA) plus 1/2.
// Below -9: its packet exp (pexp_float, Eigen/src/Core/arch/Default/GenericPacketMathFunctions.h:
// x clamped to +-88.723, m = floor(x log2(e) + 1/2), Cephes' polynomial in r = x - m ln 2 with
// ln 2 in two parts, then pldexp_generic's 2^m as four factors, and the max with x). Eigen
// evaluates the exp only for a packet with such a lane and then selects lane by lane, so a
// lane's value never depends on its neighbours. The exp path here reads min(x, -9), which is x
// wherever it is selected and keeps the other lanes' discarded work finite; floor is exact
// either way (Eigen's SSE2 floor rounds and corrects, this truncates and corrects).
template <class F>
ERTS_INLINE F exp_eigen(F x_in) {
  const F hi = splat<F>(88.723f), lo = splat<F>(-88.723f);
  const F x1 = hi < x_in ? hi : x_in;
  const F x = lo > x1 ? lo : x1;
  const F t = x * 1.44269504088896341f + 0.5f;
  const F tr = int_to_float<F>(truncate_to_int(t));
  const F m = tr > t ? tr - 1.0f : tr;
  F r = m * -0.693359375f + x;
  r = m * 2.12194440e-4f + r;
  const F r2 = r * r, r3 = r2 * r;
  F y = 1.9875691500E-4f * r + 1.3981999507E-3f;
  F y1 = 4.1665795894E-2f * r + 1.6666665459E-1f;
  const F y2 = r + 1.0f;
  y = y * r + 8.3334519073E-3f;
  y1 = y1 * r + 5.0000001201E-1f;
  y = y * r3 + y1;
  y = y * r2 + y2;
  // pldexp_generic(y, m): e = m clamped to +-278, b = e >> 2, ((y 2^b) 2^b) 2^b 2^(e - 3b)
  const F emin = splat<F>(-278.0f), emax = splat<F>(278.0f);
  const F mc1 = emin > m ? emin : m;
  const F mc = emax < mc1 ? emax : mc1;
  const LaneInt_t<F> e = truncate_to_int(mc);
  const LaneInt_t<F> b = e >> 2;
  const F c = exponent_bits<F>(b + 127);
  const F out = ((y * c) * c) * c * exponent_bits<F>(((e - b) - b) - b + 127);
  return x_in > out ? x_in : out;
}

template <class F>
ERTS_INLINE F logistic_eigen(F a) {
  const F cutoff = splat<F>(15.6437711715698242f);
  const F x = cutoff < a ? cutoff : a;
  const F x2 = x * x;
  const F p = x * horner(x2, {4.37031012579801e-11f, 1.15627324459942e-07f, 6.08574864600143e-05f,
                              8.51377133304701e-03f, 2.48287947061529e-01f});
  const F q = horner(x2, {6.10247389755681e-13f, 5.76102136993427e-09f, 6.29106785017040e-06f,
                          1.70198817374094e-03f, 1.16817656904453e-01f, 9.93151921023180e-01f});
  const F rational = p / q + 0.5f;
  const F floor9 = splat<F>(-9.0f);
  const auto small = a < floor9;
  if (!any_lane(small)) return rational;  // as Eigen: the exp only where a lane needs it
  const F e = exp_eigen<F>(small ? a : floor9);
  return small ? e : rational;
}

// n values in place through fn, a vector of VB bytes at a time; the last, partial vector is
// padded with zeros (whose lanes are discarded).
template <class T, int VB, class Fn>
ERTS_INLINE void map_lanes(Idx n, T* x, Fn fn) {
  using V = typename VecOf<T, VB>::type;
  constexpr Idx L = VB / static_cast<int>(sizeof(T));
  Idx i = 0;
  for (; i + L <= n; i += L) store_u<V>(x + i, fn(load_u<V>(x + i)));
  if (i < n) {
    V v{};
    __builtin_memcpy(&v, x + i, static_cast<std::size_t>(n - i) * sizeof(T));
    v = fn(v);
    __builtin_memcpy(x + i, &v, static_cast<std::size_t>(n - i) * sizeof(T));
  }
}

template <int VB>
ERTS_INLINE void tanh_impl(Idx n, float* x) {
  map_lanes<float, VB>(n, x, [](auto v) ERTS_INLINE_LAMBDA { return tanh_eigen(v); });
}
template <int VB>
ERTS_INLINE void logistic_impl(Idx n, float* x) {
  map_lanes<float, VB>(n, x, [](auto v) ERTS_INLINE_LAMBDA { return logistic_eigen(v); });
}

// A loop over i in [0, n) a vector at a time: body(i, lanes) with lanes = L (a whole vector, a
// compile-time size) or, for the last, the lanes left.
template <Idx L, class Body>
ERTS_INLINE void by_vectors(Idx n, Body body) {
  Idx i = 0;
  for (; i + L <= n; i += L) body(i, std::integral_constant<Idx, L>{});
  if (i < n) body(i, n - i);
}

template <class V, class T, class W>
ERTS_INLINE V load_lanes(const T* p, W lanes) {
  if constexpr (!std::is_integral_v<W>) {  // a whole vector
    return load_u<V>(p);
  } else {
    V v{};
    __builtin_memcpy(&v, p, static_cast<std::size_t>(lanes) * sizeof(T));
    return v;
  }
}
template <class V, class T, class W>
ERTS_INLINE void store_lanes(T* p, const V& v, W lanes) {
  if constexpr (!std::is_integral_v<W>)
    store_u<V>(p, v);
  else
    __builtin_memcpy(p, &v, static_cast<std::size_t>(lanes) * sizeof(T));
}

// ReLU's backward on explicit vectors: the vectoriser leaves the loop scalar with a branch on
// SSE2 and AVX2 (a misprediction a sign change); a vector select gives each lane the same
// product by exactly 1 or 0.
template <class T, int VB>
ERTS_INLINE void relu_backward_impl(Idx n, T* __restrict d, const T* __restrict a) {
  using V = typename VecOf<T, VB>::type;
  constexpr Idx L = VB / static_cast<int>(sizeof(T));
  const V one = V{} + T(1), zero = V{};
  Idx i = 0;
  for (; i + L <= n; i += L)
    store_u<V>(d + i, load_u<V>(d + i) * (load_u<V>(a + i) > zero ? one : zero));
  for (; i < n; ++i) d[i] = d[i] * (a[i] > T(0) ? T(1) : T(0));
}

// One LSTM step after its products, for `batch` columns of 4H gate pre-activations z (lstm.hpp
// has the equations): the gates in place (logistic on i, f, o; tanh on g), then
// c = f c_prev + i g, tc = tanh c, h = o tc, each operation rounded on its own, in the order
// of the Eigen expressions that computed them before.
template <int VB>
ERTS_INLINE void lstm_forward_cell_impl(Idx hd, Idx batch, float* z, const float* cp, float* c,
                                        float* tc, float* h) {
  using V = typename VecOf<float, VB>::type;
  constexpr Idx L = VB / 4;
  for (Idx q = 0; q < batch; ++q) {
    float* zi = z + q * 4 * hd;
    float* zf = zi + hd;
    float* zg = zf + hd;
    float* zo = zg + hd;
    const Idx o = q * hd;
    by_vectors<L>(hd, [&](Idx i, auto w) ERTS_INLINE_LAMBDA {
      const V gi = logistic_eigen<V>(load_lanes<V>(zi + i, w));
      const V gf = logistic_eigen<V>(load_lanes<V>(zf + i, w));
      const V gg = tanh_eigen<V>(load_lanes<V>(zg + i, w));
      const V go = logistic_eigen<V>(load_lanes<V>(zo + i, w));
      const V ct = gf * load_lanes<V>(cp + o + i, w) + gi * gg;
      const V t = tanh_eigen<V>(ct);
      store_lanes(zi + i, gi, w), store_lanes(zf + i, gf, w);
      store_lanes(zg + i, gg, w), store_lanes(zo + i, go, w);
      store_lanes(c + o + i, ct, w), store_lanes(tc + o + i, t, w);
      store_lanes(h + o + i, go * t, w);
    });
  }
}

// Its backward before the products: from dL/dh_t (dh, columns ldh apart) plus the carried
// dh_next and dc_next, the gates, tanh c_t and c_{t-1}: dc = dc_next + dh o (1 - tc^2), each
// gate's dz, and dc_next becomes what step t-1's cell receives, dc f keep.
template <class T, int VB>
ERTS_INLINE void lstm_backward_cell_impl(Idx hd, Idx batch, const T* gates, const T* tc,
                                         const T* cp, const T* dh, Idx ldh, const T* dh_next,
                                         T* dc_next, const T* keep, T* dz) {
  using V = typename VecOf<T, VB>::type;
  constexpr Idx L = VB / static_cast<int>(sizeof(T));
  for (Idx q = 0; q < batch; ++q) {
    const T* gi = gates + q * 4 * hd;
    const T* gf = gi + hd;
    const T* gg = gf + hd;
    const T* go = gg + hd;
    T* di = dz + q * 4 * hd;
    T* df = di + hd;
    T* dg = df + hd;
    T* dout = dg + hd;
    const Idx o = q * hd;
    const T k = keep[q];
    by_vectors<L>(hd, [&](Idx i, auto w) ERTS_INLINE_LAMBDA {
      const V vi = load_lanes<V>(gi + i, w), vf = load_lanes<V>(gf + i, w);
      const V vg = load_lanes<V>(gg + i, w), vo = load_lanes<V>(go + i, w);
      const V t = load_lanes<V>(tc + o + i, w);
      const V dht = load_lanes<V>(dh + q * ldh + i, w) + load_lanes<V>(dh_next + o + i, w);
      const V dc = load_lanes<V>(dc_next + o + i, w) + dht * vo * (T(1) - t * t);
      store_lanes(di + i, V(dc * vg * vi * (T(1) - vi)), w);
      store_lanes(df + i, V(dc * load_lanes<V>(cp + o + i, w) * vf * (T(1) - vf)), w);
      store_lanes(dg + i, V(dc * vi * (T(1) - vg * vg)), w);
      store_lanes(dout + i, V(dht * t * vo * (T(1) - vo)), w);
      store_lanes(dc_next + o + i, V(dc * vf * k), w);
    });
  }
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
// bytes of the explicit vectors (the gemm, ReLU's backward, the gates and the cells); the other
// element-wise loops are vectorised by the compiler.
#define ERTS_VARIANTS(SUFFIX, ATTR, VB)                                                       \
  template <class T>                                                                        \
  ATTR void gemm_##SUFFIX(Idx m, Idx n, Idx k, const T* a, Idx lda, const T* b, Idx b_rs,   \
                          Idx b_cs, T* c, Idx ldc, GemmInit init, const T* bias) {          \
    gemm_impl<T, VB>(m, n, k, a, lda, b, b_rs, b_cs, c, ldc, init, bias);                   \
  }                                                                                         \
  template <class T>                                                                        \
  ATTR void relu_backward_##SUFFIX(Idx n, T* d, const T* a) {                               \
    relu_backward_impl<T, VB>(n, d, a);                                                     \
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
    tanh_impl<VB>(n, x);                                                                       \
  }                                                                                        \
  template <class T>                                                                       \
  ATTR void logistic_##SUFFIX(Idx n, T* x) { logistic_impl<VB>(n, x); }                        \
  template <class T>                                                                       \
  ATTR void lstm_forward_cell_##SUFFIX(Idx hd, Idx b, T* z, const T* cp, T* c, T* tc, T* h) { \
    lstm_forward_cell_impl<VB>(hd, b, z, cp, c, tc, h);                                        \
  }                                                                                        \
  template <class T>                                                                       \
  ATTR void lstm_backward_cell_##SUFFIX(Idx hd, Idx b, const T* g, const T* tc, const T* cp, \
                                        const T* dh, Idx ldh, const T* dhn, T* dcn,        \
                                        const T* keep, T* dz) {                            \
    lstm_backward_cell_impl<T, VB>(hd, b, g, tc, cp, dh, ldh, dhn, dcn, keep, dz);             \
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
template <class T>
void logistic_d(Idx n, T* x) { ERTS_DISPATCH(logistic, n, x) }
template <class T>
void lstm_forward_cell_d(Idx hd, Idx b, T* z, const T* cp, T* c, T* tc, T* h) {
  ERTS_DISPATCH(lstm_forward_cell, hd, b, z, cp, c, tc, h)
}
template <class T>
void lstm_backward_cell_d(Idx hd, Idx b, const T* g, const T* tc, const T* cp, const T* dh,
                          Idx ldh, const T* dhn, T* dcn, const T* keep, T* dz) {
  ERTS_DISPATCH(lstm_backward_cell, hd, b, g, tc, cp, dh, ldh, dhn, dcn, keep, dz)
}
#undef ERTS_DISPATCH

}  // namespace

void relu_backward(Idx n, float* d, const float* a) { relu_backward_d(n, d, a); }
void tanh(Idx n, float* x) { tanh_d(n, x); }
void logistic(Idx n, float* x) { logistic_d(n, x); }
void lstm_forward_cell(Idx hidden, Idx batch, float* z, const float* c_prev, float* c,
                       float* tanh_c, float* h) {
  lstm_forward_cell_d(hidden, batch, z, c_prev, c, tanh_c, h);
}
void lstm_backward_cell(Idx hidden, Idx batch, const float* gates, const float* tanh_c,
                        const float* c_prev, const float* dh, Idx ldh, const float* dh_next,
                        float* dc_next, const float* keep, float* dz) {
  lstm_backward_cell_d(hidden, batch, gates, tanh_c, c_prev, dh, ldh, dh_next, dc_next, keep, dz);
}
void lstm_backward_cell(Idx hidden, Idx batch, const double* gates, const double* tanh_c,
                        const double* c_prev, const double* dh, Idx ldh, const double* dh_next,
                        double* dc_next, const double* keep, double* dz) {
  lstm_backward_cell_d(hidden, batch, gates, tanh_c, c_prev, dh, ldh, dh_next, dc_next, keep, dz);
}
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
  // 4 x 4 blocks through SSE registers (the baseline ISA: no dispatch), a transpose being only
  // moves; the edges that are not whole blocks element by element. A column block of 4 walks
  // down the rows, so the 4 output rows it writes stay in L1 across the next column blocks.
  typedef float V4 __attribute__((vector_size(16)));
  typedef std::int32_t I4 __attribute__((vector_size(16)));
  constexpr I4 lo{0, 4, 1, 5}, hi{2, 6, 3, 7}, first{0, 1, 4, 5}, second{2, 3, 6, 7};
  const Idx rows4 = rows / 4 * 4, cols4 = cols / 4 * 4;
  for (Idx j0 = 0; j0 < cols4; j0 += 4)
    for (Idx i0 = 0; i0 < rows4; i0 += 4) {
      V4 v[4];
      for (int q = 0; q < 4; ++q) __builtin_memcpy(&v[q], a + i0 + (j0 + q) * lda, sizeof(V4));
      const V4 t0 = __builtin_shuffle(v[0], v[1], lo);
      const V4 t1 = __builtin_shuffle(v[0], v[1], hi);
      const V4 t2 = __builtin_shuffle(v[2], v[3], lo);
      const V4 t3 = __builtin_shuffle(v[2], v[3], hi);
      const V4 r[4] = {__builtin_shuffle(t0, t2, first),
                       __builtin_shuffle(t0, t2, second),
                       __builtin_shuffle(t1, t3, first),
                       __builtin_shuffle(t1, t3, second)};
      for (int q = 0; q < 4; ++q) __builtin_memcpy(out + j0 + (i0 + q) * cols, &r[q], sizeof(V4));
    }
  for (Idx j = 0; j < cols; ++j)
    for (Idx i = j < cols4 ? rows4 : 0; i < rows; ++i) out[j + i * cols] = a[i + j * lda];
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
