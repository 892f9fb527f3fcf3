#include "components/temperature/tau_range.hpp"

#include "core/spec_builders.hpp"
#include "core/error.hpp"

namespace erts {

ParamSpec tau_min_spec() {
  return spec::real("tau_min", "0.1", "lowest tau; default: paper Table 1's range [0.1, 2.0]")
      .above(0.0);
}

ParamSpec tau_max_spec() {
  return spec::real("tau_max", "2.0", "highest tau; default: paper Table 1's range [0.1, 2.0]")
      .above(0.0);
}

void check_tau_range(const ParamSet& p, std::string_view owner) {
  const double lo = p.get_double("tau_min"), hi = p.get_double("tau_max");
  if (lo <= hi) return;
  // Point at whichever key the user gave (the later one if both).
  std::string where = p.was_given("tau_max") ? p.where("tau_max") : p.where("tau_min");
  throw BadInput(where + ": " + std::string(owner) + ": tau_min (" + format_double(lo) +
                 ") must not exceed tau_max (" + format_double(hi) + ")");
}

}  // namespace erts
