// A component's parameters, each declared once. An entry binds a member of the component's
// Config (its type, and its default: the member's initialiser) to its manifest key, one line of
// doc saying where the default comes from, and its range. The list yields the schema that the
// loader validates against and `erts list` prints (each default's text printed from Config{}),
// and reads a validated ParamSet into a Config, so a key, its default and the member it fills
// cannot disagree:
//
//   struct Config { double kappa = 1.0; int window = 100; };
//   const std::vector<Param<Config>>& params() {
//     static const std::vector<Param<Config>> p = {
//         param(&Config::kappa, "kappa", "signal scale of Eq. 1").above(0.0),
//         param(&Config::window, "window", "signals averaged").at_least(1)};
//     return p;
//   }
//   info.schema = schema_of(params());    Config c = config_of(params(), parameter_set);
//
// The member's type gives the key's: double a real, int and int64 an integer, bool a boolean,
// std::vector<int> a list of integers; an enum is a choice() among named values.
#pragma once
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/params.hpp"
#include "core/spec_builders.hpp"

namespace erts {

template <class C>
struct Param : spec::Chain<Param<C>> {
  std::function<void(const ParamSet&, C&)> read;  // fills the member from a validated set
};

namespace param_detail {
std::string default_text(double v);  // the shortest text that reads back as v ("3e-4" as 0.0003)
std::string default_text(std::int64_t v);
std::string default_text(bool v);
std::string default_text(const std::vector<int>& v);  // "[120, 84]"

template <class C>
Param<C> make(ParamType t, const std::string& name, std::string def, std::string doc,
              std::function<void(const ParamSet&, C&)> read) {
  Param<C> p;
  p.s.name = name;
  p.s.type = t;
  p.s.def = std::move(def);
  p.s.doc = std::move(doc);
  p.read = std::move(read);
  return p;
}
}  // namespace param_detail

template <class C>
Param<C> param(double C::*m, const std::string& name, std::string doc) {
  return param_detail::make<C>(ParamType::Double, name, param_detail::default_text(C{}.*m),
                               std::move(doc),
                               [m, name](const ParamSet& p, C& c) { c.*m = p.get_double(name); });
}

template <class C>
Param<C> param(int C::*m, const std::string& name, std::string doc) {
  return param_detail::make<C>(
      ParamType::Int, name, param_detail::default_text(std::int64_t{C{}.*m}), std::move(doc),
      [m, name](const ParamSet& p, C& c) { c.*m = static_cast<int>(p.get_int(name)); });
}

template <class C>
Param<C> param(std::int64_t C::*m, const std::string& name, std::string doc) {
  return param_detail::make<C>(ParamType::Int, name, param_detail::default_text(C{}.*m),
                               std::move(doc),
                               [m, name](const ParamSet& p, C& c) { c.*m = p.get_int(name); });
}

template <class C>
Param<C> param(bool C::*m, const std::string& name, std::string doc) {
  return param_detail::make<C>(ParamType::Bool, name, param_detail::default_text(C{}.*m),
                               std::move(doc),
                               [m, name](const ParamSet& p, C& c) { c.*m = p.get_bool(name); });
}

// Each element's range is the key's (.at_least(1): every width at least 1).
template <class C>
Param<C> param(std::vector<int> C::*m, const std::string& name, std::string doc) {
  return param_detail::make<C>(ParamType::IntList, name, param_detail::default_text(C{}.*m),
                               std::move(doc), [m, name](const ParamSet& p, C& c) {
                                 (c.*m).clear();
                                 for (const std::int64_t v : p.get_int_list(name))
                                   (c.*m).push_back(static_cast<int>(v));
                               });
}

// An enum member, its manifest names in the order `erts list` and messages give them.
template <class C, class E>
requires std::is_enum_v<E> Param<C> choice(E C::*m, const std::string& name,
                                           std::vector<std::pair<std::string, E>> names,
                                           std::string doc) {
  std::string def;
  std::vector<std::string> choices;
  for (const auto& [n, v] : names) {
    choices.push_back(n);
    if (v == C{}.*m) def = n;
  }
  if (def.empty()) throw std::logic_error("choice " + name + ": the member's default has no name");
  Param<C> p = param_detail::make<C>(ParamType::Enum, name, std::move(def), std::move(doc),
                                     [m, name, names](const ParamSet& p, C& c) {
                                       for (const auto& [n, v] : names)
                                         if (n == p.get_string(name)) c.*m = v;
                                     });
  p.s.choices = std::move(choices);
  return p;
}

template <class C>
Schema schema_of(const std::vector<Param<C>>& params) {
  Schema s;
  for (const auto& p : params) s.push_back(p.s);
  return s;
}

template <class C>
C config_of(const std::vector<Param<C>>& params, const ParamSet& set) {
  C c;
  for (const auto& p : params) p.read(set, c);
  return c;
}

}  // namespace erts
