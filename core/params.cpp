#include "core/params.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "core/error.hpp"

namespace erts {

std::string_view to_string(ParamType t) {
  switch (t) {
    case ParamType::Int: return "int";
    case ParamType::Double: return "float";
    case ParamType::Bool: return "bool";
    case ParamType::String: return "string";
    case ParamType::Enum: return "enum";
    case ParamType::IntList: return "int list";
  }
  return "?";
}

std::optional<double> parse_double(std::string_view s) {
  if (s.empty()) return std::nullopt;
  std::string str(s);
  if (str == "inf" || str == ".inf" || str == "+inf") return HUGE_VAL;
  if (str == "-inf" || str == "-.inf") return -HUGE_VAL;
  char* end = nullptr;
  errno = 0;
  double v = std::strtod(str.c_str(), &end);
  if (end != str.c_str() + str.size() || errno == ERANGE) return std::nullopt;
  if (std::isnan(v)) return std::nullopt;
  return v;
}

std::optional<std::int64_t> parse_int(std::string_view s) {
  if (s.empty()) return std::nullopt;
  std::string str(s);
  // Accept "10000" and "10_000"-free plain digits; also integral floats written "1e4".
  char* end = nullptr;
  errno = 0;
  long long v = std::strtoll(str.c_str(), &end, 10);
  if (end == str.c_str() + str.size() && errno == 0) return v;
  auto d = parse_double(s);
  if (d && std::isfinite(*d) && std::floor(*d) == *d && std::fabs(*d) < 9.0e15)
    return static_cast<std::int64_t>(*d);
  return std::nullopt;
}

std::optional<bool> parse_bool(std::string_view s) {
  if (s == "true" || s == "True" || s == "yes" || s == "on") return true;
  if (s == "false" || s == "False" || s == "no" || s == "off") return false;
  return std::nullopt;
}

std::optional<std::vector<std::int64_t>> parse_int_list(std::string_view s) {
  std::string t(s);
  const auto b = t.find_first_not_of(' '), e = t.find_last_not_of(' ');
  t = b == std::string::npos ? "" : t.substr(b, e - b + 1);
  if (t.size() >= 2 && t.front() == '[' && t.back() == ']') t = t.substr(1, t.size() - 2);
  std::vector<std::int64_t> out;
  if (t.find_first_not_of(' ') == std::string::npos) return out;
  std::stringstream ss(t);
  for (std::string item; std::getline(ss, item, ',');) {
    const auto ib = item.find_first_not_of(' '), ie = item.find_last_not_of(' ');
    if (ib == std::string::npos) return std::nullopt;
    const auto v = parse_int(item.substr(ib, ie - ib + 1));
    if (!v) return std::nullopt;
    out.push_back(*v);
  }
  return out;
}

std::string format_double(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

static std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::optional<std::string> did_you_mean(std::string_view name,
                                        const std::vector<std::string>& candidates) {
  std::optional<std::string> best;
  std::size_t best_d = std::max<std::size_t>(2, name.size() / 3) + 1;
  for (const auto& c : candidates) {
    std::size_t d = edit_distance(name, c);
    if (d < best_d) best_d = d, best = c;
  }
  return best;
}

std::pair<std::string, std::string> split_assignment(std::string_view arg) {
  auto eq = arg.find('=');
  if (eq == std::string_view::npos || eq == 0)
    throw BadInput("--set " + std::string(arg) + ": expected key=value");
  return {std::string(arg.substr(0, eq)), std::string(arg.substr(eq + 1))};
}

static std::string range_text(const ParamSpec& p) {
  std::ostringstream o;
  if (p.lo && p.hi)
    o << (p.lo_open ? "(" : "[") << format_double(*p.lo) << ", " << format_double(*p.hi)
      << (p.hi_open ? ")" : "]");
  else if (p.lo)
    o << (p.lo_open ? "> " : ">= ") << format_double(*p.lo);
  else if (p.hi)
    o << (p.hi_open ? "< " : "<= ") << format_double(*p.hi);
  return o.str();
}

ParamSet ParamSet::parse(const Schema& schema, const RawParams& raw, std::string_view owner,
                         std::string_view where) {
  ParamSet out;
  out.default_where_ = std::string(where);
  for (const auto& entry : raw) {
    const std::string& key = entry.first;
    const RawValue& rv = entry.second;
    if (std::none_of(schema.begin(), schema.end(), [&](const ParamSpec& p) { return p.name == key; })) {
      std::vector<std::string> names;
      for (const auto& p : schema) names.push_back(p.name);
      std::string msg = rv.where + ": unknown key '" + key + "' for " + std::string(owner);
      // The component's name key is not a parameter, but a misspelt `type` (`typ`) must be
      // suggested as one rather than the nearest parameter (`tau`). Owners are "<role> <name>"
      // (the env's key is `id`), "budget" or "eval".
      std::vector<std::string> hint = names;
      const std::string own(owner);
      if (own.rfind("env ", 0) == 0)
        hint.push_back("id");
      else if (own.find(' ') != std::string::npos)
        hint.push_back("type");
      if (auto s = did_you_mean(key, hint)) msg += " (did you mean '" + *s + "'?)";
      msg += "; known keys:";
      for (const auto& n : names) msg += " " + n;
      throw BadInput(msg);
    }
  }
  for (const auto& p : schema) {
    auto it = raw.find(p.name);
    Value v;
    v.type = p.type;
    std::string_view text;
    if (it != raw.end()) {
      text = it->second.text;
      v.given = true;
      v.where = it->second.where;
    } else if (p.required) {
      throw BadInput(std::string(where.empty() ? std::string_view("manifest") : where) + ": " +
                     std::string(owner) + " needs '" + p.name + "' (" + p.doc + ")");
    } else {
      text = p.def;  // placed at `where` (default_where_): not copied into every value
    }
    auto bad = [&](const std::string& expected) {
      return BadInput((v.given ? v.where : out.default_where_) + ": " + std::string(owner) + "." +
                      p.name + " = '" + std::string(text) + "': expected " + expected);
    };
    auto check_range = [&](double x) {
      bool ok = true;
      if (p.lo) ok = ok && (p.lo_open ? x > *p.lo : x >= *p.lo);
      if (p.hi) ok = ok && (p.hi_open ? x < *p.hi : x <= *p.hi);
      if (!ok) throw bad(std::string(to_string(p.type)) + " in " + range_text(p));
    };
    switch (p.type) {
      case ParamType::Double: {
        auto d = parse_double(text);
        if (!d) throw bad("a number");
        check_range(*d);
        v.d = *d;
        out.canonical_[p.name] = format_double(*d);
        break;
      }
      case ParamType::Int: {
        auto i = parse_int(text);
        if (!i) throw bad("an integer");
        check_range(static_cast<double>(*i));
        v.i = *i;
        out.canonical_[p.name] = std::to_string(*i);
        break;
      }
      case ParamType::Bool: {
        auto b = parse_bool(text);
        if (!b) throw bad("true or false");
        v.b = *b;
        out.canonical_[p.name] = *b ? "true" : "false";
        break;
      }
      case ParamType::Enum: {
        if (std::find(p.choices.begin(), p.choices.end(), text) == p.choices.end()) {
          std::string c;
          for (const auto& ch : p.choices) c += (c.empty() ? "" : " | ") + ch;
          std::string msg = "one of " + c;
          if (auto s = did_you_mean(text, p.choices)) msg += " (did you mean '" + *s + "'?)";
          throw bad(msg);
        }
        v.s = text;
        out.canonical_[p.name] = text;
        break;
      }
      case ParamType::String:
        v.s = text;
        out.canonical_[p.name] = text;
        break;
      case ParamType::IntList: {
        auto l = parse_int_list(text);
        if (!l) throw bad("a list of integers, e.g. [120, 84]");
        std::string can = "[";
        for (std::size_t k = 0; k < l->size(); ++k) {
          check_range(static_cast<double>((*l)[k]));
          can += (k ? "," : "") + std::to_string((*l)[k]);
        }
        v.list = std::move(*l);
        out.canonical_[p.name] = can + "]";
        break;
      }
    }
    if (!p.in_id_at_default) {
      bool at_default = !v.given;
      if (!at_default) {  // given: equal to the default's canonical text?
        ParamSpec d = p;
        d.in_id_at_default = true;
        d.required = false;
        at_default = ParamSet::parse({d}, {}, owner, where).canonical_.at(p.name) ==
                     out.canonical_.at(p.name);
      }
      if (at_default) out.canonical_.erase(p.name);
    }
    out.values_.emplace(p.name, std::move(v));
  }
  return out;
}

const ParamSet::Value& ParamSet::at(std::string_view name, ParamType expect) const {
  auto it = values_.find(name);
  if (it == values_.end())
    throw std::logic_error("ParamSet: no parameter '" + std::string(name) + "' in the schema");
  bool ok = it->second.type == expect ||
            (expect == ParamType::String && it->second.type == ParamType::Enum);
  if (!ok) throw std::logic_error("ParamSet: '" + std::string(name) + "' read as the wrong type");
  return it->second;
}

double ParamSet::get_double(std::string_view n) const { return at(n, ParamType::Double).d; }
std::int64_t ParamSet::get_int(std::string_view n) const { return at(n, ParamType::Int).i; }
bool ParamSet::get_bool(std::string_view n) const { return at(n, ParamType::Bool).b; }
const std::string& ParamSet::get_string(std::string_view n) const {
  return at(n, ParamType::String).s;
}
const std::vector<std::int64_t>& ParamSet::get_int_list(std::string_view n) const {
  return at(n, ParamType::IntList).list;
}
bool ParamSet::has(std::string_view n) const { return values_.find(n) != values_.end(); }
bool ParamSet::was_given(std::string_view n) const {
  auto it = values_.find(n);
  return it != values_.end() && it->second.given;
}
std::string ParamSet::where(std::string_view n) const {
  auto it = values_.find(n);
  if (it == values_.end()) return std::string();
  return it->second.given ? it->second.where : default_where_;
}

}  // namespace erts
