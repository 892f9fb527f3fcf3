#include "core/config_fields.hpp"

#include <charconv>
#include <system_error>

namespace erts::param_detail {

namespace {
std::string shortest(double v, std::chars_format f) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, f);  // shortest round-trip digits
  std::string s(buf, r.ptr);
  // The exponent without its sign's '+' and its padding zero: "1e-05" -> "1e-5".
  if (const auto e = s.find('e'); e != std::string::npos) {
    std::size_t d = e + 1;
    if (s[d] == '+') s.erase(d, 1);
    else if (s[d] == '-') ++d;
    while (d + 1 < s.size() && s[d] == '0') s.erase(d, 1);
  }
  return s;
}
}  // namespace

// The shorter of the plain and the scientific form ("0.5", "1e-3", "3e-4"), a whole number
// written as a real ("1.0", "10.0"), so that the default shows the key's type.
std::string default_text(double v) {
  std::string s = shortest(v, std::chars_format::general);
  if (const std::string e = shortest(v, std::chars_format::scientific); e.size() < s.size()) s = e;
  if (s.find_first_of(".en") == std::string::npos) s += ".0";  // not 1e-3, inf, nan
  return s;
}

std::string default_text(std::int64_t v) { return std::to_string(v); }

std::string default_text(bool v) { return v ? "true" : "false"; }

std::string default_text(const std::vector<int>& v) {
  std::string s = "[";
  for (std::size_t k = 0; k < v.size(); ++k) s += (k ? ", " : "") + std::to_string(v[k]);
  return s + "]";
}

}  // namespace erts::param_detail
