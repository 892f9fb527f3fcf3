// The [tau_min, tau_max] range shared by the signal-driven temperatures (vdbe_softmax, erts):
// its two schema entries and the cross-key rule tau_min <= tau_max.
#pragma once
#include <string_view>

#include "core/params.hpp"

namespace erts {

// Defaults are Table 1's range [0.1, 2.0] (Table 2 uses [0.2, 3.0]).
ParamSpec tau_min_spec();
ParamSpec tau_max_spec();
// Throws BadInput "<where>: <owner>: tau_min (a) must not exceed tau_max (b)".
void check_tau_range(const ParamSet& p, std::string_view owner);

}  // namespace erts
