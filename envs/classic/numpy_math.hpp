// numpy 1.24's float64 np.sin / np.cos, and libm's pow(x, 2), as Gymnasium's recordings
// computed them, bit for bit.
//
// On an AVX512_SKX CPU (the recording machine kind), numpy 1.24 evaluates float64 sin and cos,
// scalars included, with Intel's SVML "la" kernels (numpy/core/src/umath/
// loops_umath_fp.dispatch.c.src: __svml_sin8 / __svml_cos8 from numpy/SVML
// linux/avx512/svml_z0_{sin,cos}_d_la.s), not with libm: the two disagree in the last bit for
// about half of all arguments, and CartPole's unstable balancing (open-loop replay of a 500-step
// scripted episode) amplifies one ulp to O(1) within 300 steps. These are scalar ports of the
// kernels' main paths: the same constants, the same fused multiply-adds in the same order.
// std::fma is exact (IEEE fusedMultiplyAdd), so the result does not depend on whether the CPU
// has an FMA unit; only the speed does. Arguments beyond the kernels' fast range (|x| > 2^24
// for sin, ~2.6e7 for cos, and NaN/inf), which no classic-control env reaches, fall back to
// libm.
#pragma once
#include <bit>
#include <cmath>
#include <cstdint>

namespace erts::envs::classic::np {

namespace detail {
inline double from_bits(std::uint64_t b) { return std::bit_cast<double>(b); }
inline std::uint64_t bits(double d) { return std::bit_cast<std::uint64_t>(d); }
}  // namespace detail

// __svml_sin8 (svml_z0_sin_d_la.s): x = N*pi + R, sin x = (-1)^N sin R, R from a three-part pi.
inline double sin(double x) {
  using detail::bits;
  using detail::from_bits;
  const double inv_pi = from_bits(0x3fd45f306dc9c883);
  const double shifter = from_bits(0x4338000000000000);  // 1.5 * 2^52
  const double pi1 = from_bits(0x400921fb54442d18), pi2 = from_bits(0x3ca1a62633145c06),
               pi3 = from_bits(0x395c1cd129024e09);
  const double c1 = from_bits(0xbfc55555555554a8), c2 = from_bits(0x3f8111111110a573),
               c3 = from_bits(0xbf2a01a019a659dd), c4 = from_bits(0x3ec71de3806add1a),
               c5 = from_bits(0xbe5ae6355aaa4a53), c6 = from_bits(0x3de60e6bee01d83e),
               c7 = from_bits(0xbd69f1517e9f65f0);
  if (!(std::fabs(x) <= 16777216.0)) return std::sin(x);  // the kernel's long-reduction path
  const double nsh = std::fma(x, inv_pi, shifter);
  std::uint64_t sign = bits(nsh) << 63;
  if (x == 0.0) sign ^= bits(x);  // the kernel's vxorpd under the x == -0.0 mask
  const double dn = nsh - shifter;
  double r = std::fma(-dn, pi1, x);
  r = std::fma(-pi2, dn, r);
  const double r2 = r * r;
  const double r3 = std::fma(-pi3, dn, r);
  double p = std::fma(c7, r2, c6);
  p = std::fma(r2, p, c5);
  p = std::fma(r2, p, c4);
  p = std::fma(r2, p, c3);
  p = std::fma(r2, p, c2);
  p = std::fma(r2, p, c1);
  const double res = std::fma(r2 * r3, p, r3);
  return from_bits(bits(res) ^ sign);
}

// __svml_cos8 (svml_z0_cos_d_la.s): cos x = (-1)^N sin(|x| - (N + 1/2) pi), N = floor(|x|/pi)
// (the kernel's round-toward-zero fma, reproduced exactly with an error-free product).
inline double cos(double x) {
  using detail::bits;
  using detail::from_bits;
  const double inv_pi = from_bits(0x3fd45f306dc9c883);
  const double pi1 = from_bits(0x400921fb54442d18), pi2 = from_bits(0x3ca1a62633145c06),
               pi3 = from_bits(0x395c1cd129024e09);
  const double c1 = from_bits(0xbfc55555555554a7), c2 = from_bits(0x3f8111111110a4a8),
               c3 = from_bits(0xbf2a01a019a5b87b), c4 = from_bits(0x3ec71de38030fea0),
               c5 = from_bits(0xbe5ae63546002231), c6 = from_bits(0x3de60e6857a2f220),
               c7 = from_bits(0xbd69f0d60811aac8);
  const double ax = std::fabs(x);
  if (!(ax <= 2.6e7)) return std::cos(x);  // the kernel's long-reduction path (N > 8388606)
  if (ax < 7.450580596923828e-09) return 1.0;  // |x| < 2^-27
  // N = floor(ax * inv_pi), the product taken exactly: RZ(ax * inv_pi + 2^52) - 2^52.
  const double hi = ax * inv_pi;
  const double lo = std::fma(ax, inv_pi, -hi);
  double n = std::floor(hi);
  if (n == hi && lo < 0) n -= 1.0;
  const std::uint64_t sign = static_cast<std::uint64_t>(static_cast<std::int64_t>(n) & 1) << 63;
  const double nh = n + 0.5;
  double r = std::fma(nh, pi1, -ax);  // vfmsub: (N + .5) pi1 - |x|
  r = std::fma(pi2, nh, r);
  const double r2 = r * r;
  const double r3 = from_bits(bits(std::fma(pi3, nh, r)) ^ sign);
  double p = std::fma(c7, r2, c6);
  p = std::fma(r2, p, c5);
  p = std::fma(r2, p, c4);
  p = std::fma(r2, p, c3);
  p = std::fma(r2, p, c2);
  p = std::fma(r2, p, c1);
  return std::fma(r3 * r2, p, r3);
}

// x ** 2 for a float64 x, as numpy's scalar power (npy_pow) and Python's float ** 2 and
// math.pow(x, 2) evaluate it: libm's pow, which is not always x * x (glibc's pow is within
// 0.52 ulp, not correctly rounded: ~1e-3 of arguments differ in the last bit). The volatile
// exponent keeps the compiler from folding pow(x, 2.0) into x * x.
inline double pow2(double x) {
  static volatile double two = 2.0;
  return std::pow(x, two);
}

}  // namespace erts::envs::classic::np
