#include "core/trial_log.hpp"

#include <cmath>
#include <cstdio>

namespace erts {

std::string Digest::hex() const {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h_));
  return buf;
}

std::string trial_digest(const TrialLog& log, std::span<const double> params) {
  Digest d;
  for (const auto& [name, s] : log.curves()) {
    if (is_wall_clock_curve(name)) continue;
    d.add(name);
    d.add(std::span<const double>(s.x));
    d.add(std::span<const double>(s.y));
  }
  d.add(std::string("params"));
  d.add(params);
  return d.hex();
}

std::string first_non_finite(const TrialLog& log) {
  for (const auto& [name, s] : log.curves())
    for (std::size_t i = 0; i < s.y.size(); ++i)
      if (!std::isfinite(s.y[i]) || !std::isfinite(s.x[i]))
        return name + "[" + std::to_string(i) + "]";
  return {};
}

}  // namespace erts
