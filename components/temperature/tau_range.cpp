#include "components/temperature/tau_range.hpp"

#include "core/error.hpp"

namespace erts {

void check_tau_range(const ParamSet& p, std::string_view owner) {
  const double lo = p.get_double("tau_min"), hi = p.get_double("tau_max");
  if (lo <= hi) return;
  // Point at whichever key the user gave (the later one if both).
  std::string where = p.was_given("tau_max") ? p.where("tau_max") : p.where("tau_min");
  throw BadInput(where + ": " + std::string(owner) + ": tau_min (" + format_double(lo) +
                 ") must not exceed tau_max (" + format_double(hi) + ")");
}

}  // namespace erts
