// Small helpers shared by the classic-control envs.
#pragma once
#include <cmath>
#include <string>

#include "core/params.hpp"

namespace erts::envs::classic {

// numpy's float64 -> float32 cast (round to nearest), held back in double.
// The empty asm keeps the rounding: GCC 12.2 at -O3 SLP-vectorizes two adjacent
// `d = (double)(float)x` stores into cvtpd2ps + cvtps2pd and then folds that pair away,
// silently storing the unrounded doubles (reproduced on Debian 12's g++ 12.2.0-14).
inline double f32(double x) {
  float f = static_cast<float>(x);
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
  asm("" : "+x"(f));
#else
  volatile float v = f;
  f = v;
#endif
  return static_cast<double>(f);
}

// `max_episode_steps`: Gymnasium's TimeLimit, with the id's registered default
// (gymnasium/envs/__init__.py).
inline ParamSpec max_episode_steps_spec(int gymnasium_default) {
  ParamSpec p;
  p.name = "max_episode_steps";
  p.type = ParamType::Int;
  p.def = std::to_string(gymnasium_default);
  p.lo = 0;
  p.doc = "TimeLimit truncation; default " + p.def +
          " as registered in gymnasium/envs/__init__.py; 0: no limit";
  return p;
}

// numpy's float64 remainder (npy_divmod): the result takes the divisor's sign, as Python's %.
inline double py_mod(double a, double b) {
  double m = std::fmod(a, b);
  if (m != 0.0) {
    if ((b < 0) != (m < 0)) m += b;
  } else {
    m = std::copysign(0.0, b);
  }
  return m;
}

}  // namespace erts::envs::classic
