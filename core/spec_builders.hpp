// Readable parameter-schema entries for components (GCC warns on partially designated
// ParamSpec initialisers under -Wextra, and a positional one hides which number is which):
//   real("kappa", "1.0", "signal scale of Eq. 1").above(0.0)
//   integer("window", "100", "signals averaged").at_least(1)
//   choice("signal", "td_error", {"td_error", "reward_std"}, "the error signal")
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "core/params.hpp"

namespace erts::spec {

// The range and flag setters on a ParamSpec `s`, returning the derived builder so they chain
// (Builder here; Param<Config> in core/config_fields.hpp).
template <class Self>
struct Chain {
  ParamSpec s;
  Self& above(double v) {
    s.lo = v;
    s.lo_open = true;
    return self();
  }
  Self& at_least(double v) {
    s.lo = v;
    s.lo_open = false;
    return self();
  }
  Self& below(double v) {
    s.hi = v;
    s.hi_open = true;
    return self();
  }
  Self& at_most(double v) {
    s.hi = v;
    s.hi_open = false;
    return self();
  }
  // Left out of the canonical configuration (and the trial id) at its default: a parameter
  // added later whose default changes nothing (ParamSpec::in_id_at_default).
  Self& not_in_id_at_default() {
    s.in_id_at_default = false;
    return self();
  }
  // The default departs from the reference the docs name (ParamSpec::departs).
  Self& departs(std::string note) {
    s.departs = std::move(note);
    return self();
  }

 private:
  Self& self() { return static_cast<Self&>(*this); }
};

struct Builder : Chain<Builder> {
  operator ParamSpec() const { return s; }  // NOLINT: implicit on purpose (Schema lists)
};

inline Builder make(std::string name, ParamType t, std::string def, std::string doc) {
  Builder b;
  b.s.name = std::move(name);
  b.s.type = t;
  b.s.def = std::move(def);
  b.s.doc = std::move(doc);
  return b;
}
inline Builder real(std::string name, std::string def, std::string doc) {
  return make(std::move(name), ParamType::Double, std::move(def), std::move(doc));
}
inline Builder integer(std::string name, std::string def, std::string doc) {
  return make(std::move(name), ParamType::Int, std::move(def), std::move(doc));
}
inline Builder boolean(std::string name, std::string def, std::string doc) {
  return make(std::move(name), ParamType::Bool, std::move(def), std::move(doc));
}
inline Builder int_list(std::string name, std::string def, std::string doc) {
  return make(std::move(name), ParamType::IntList, std::move(def), std::move(doc));
}
inline Builder choice(std::string name, std::string def, std::vector<std::string> choices,
                      std::string doc) {
  Builder b = make(std::move(name), ParamType::Enum, std::move(def), std::move(doc));
  b.s.choices = std::move(choices);
  return b;
}

}  // namespace erts::spec
