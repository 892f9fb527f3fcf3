// The [tau_min, tau_max] range shared by the signal-driven temperatures (vdbe_softmax, erts):
// its two schema entries and the cross-key rule tau_min <= tau_max.
#pragma once
#include <string_view>

#include "core/config_fields.hpp"
#include "core/params.hpp"

namespace erts {

// The two keys, bound to a temperature's Config members (whose defaults are Table 1's range
// [0.1, 2.0]; Table 2 uses [0.2, 3.0]).
template <class C>
Param<C> tau_min_param(double C::*m) {
  return param(m, "tau_min", "lowest tau; default: paper Table 1's range [0.1, 2.0]").above(0.0);
}
template <class C>
Param<C> tau_max_param(double C::*m) {
  return param(m, "tau_max", "highest tau; default: paper Table 1's range [0.1, 2.0]").above(0.0);
}
// Throws BadInput "<where>: <owner>: tau_min (a) must not exceed tau_max (b)".
void check_tau_range(const ParamSet& p, std::string_view owner);

}  // namespace erts
