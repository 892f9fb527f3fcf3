#include "reports/format.hpp"

#include <cmath>
#include <cstdio>

namespace erts::reports {

std::string fixed(double v, int digits) {
  if (std::isnan(v)) return "n/a";
  if (std::isinf(v)) return v > 0 ? "never" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  std::string s = buf;
  if (s.find_first_not_of("-0.") == std::string::npos && s[0] == '-') s.erase(0, 1);  // no "-0.0"
  return s;
}

std::string entry_text(const Entry& e, const Column& c) {
  const Summary& s = e.s;
  if (s.n == 0) return "n/a";
  if (s.all_reached())
    return fixed(s.mean, c.digits) + " [" + fixed(s.ci_lo, c.digits) + ", " + fixed(s.ci_hi, c.digits) + "]";
  const std::string k = std::to_string(s.reached) + "/" + std::to_string(s.n) + " reached";
  if (s.reached == 0) return "never (" + k + ")";
  return k + ", median " + fixed(s.median, c.digits);
}

std::string paper_text(const Entry& e, const Column& c) {
  return e.has_paper ? fixed(e.paper, c.digits) : "";
}

std::string row_text(const Row& r) {
  if (r.failed == 0) return r.label;
  return r.label + " (" + std::to_string(r.failed) + "/" + std::to_string(r.trials) + " failed)";
}

std::string exact(double v) {
  if (std::isnan(v)) return "";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

const char* better_text(Better b) {
  switch (b) {
    case Better::higher: return "higher is better";
    case Better::lower: return "lower is better";
    case Better::none: return "no direction";
  }
  return "";
}

}  // namespace erts::reports
