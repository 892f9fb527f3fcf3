// A trial's roles, typed: an agent (or a component that builds others, as erts_per_state its
// world model and uncertainty net) asks for the interface it needs, and gets the component the
// trial's configuration names in the role bound to that interface (RoleOf, components/role_of.hpp),
// built through the trial's registry:
//
//   Roles roles(bctx);
//   auto objective = roles.make<Objective>();           // the role is there (a role default)
//   auto temperature = roles.make_if_present<Temperature>();  // null when left out
//   auto q = roles.make<Torso>()->feedforward(request, init);  // components/torso/torso.hpp
//
// No caller writes a role's name or casts what the registry built.
#pragma once
#include <algorithm>
#include <memory>
#include <optional>
#include <string>

#include "components/registry.hpp"
#include "core/error.hpp"

namespace erts {

class Roles {
 public:
  // ctx.config and ctx.registry must be set (the trial's configuration and registry).
  explicit Roles(const BuildContext& ctx) : ctx_(ctx) {
    if (!ctx.config || !ctx.registry)
      throw std::logic_error("Roles: a BuildContext without a config or a registry");
  }

  // The configuration's component of T's role, or null when the configuration leaves it out.
  template <HasRole T>
  const ComponentConfig* find() const {
    const auto it = ctx_.config->find(std::string(RoleOf<T>::name));
    return it == ctx_.config->end() ? nullptr : &it->second;
  }
  template <HasRole T>
  bool has() const {
    return find<T>() != nullptr;
  }

  // The component of T's role, built as a T with this context (or `ctx`). BadInput naming the
  // role when the configuration has none: the roles an agent requires, and those its role
  // defaults supply, are there before training starts, so this is a guard.
  template <HasRole T>
  std::unique_ptr<T> make() const {
    return make<T>(ctx_);
  }
  template <HasRole T>
  std::unique_ptr<T> make(const BuildContext& ctx) const {
    const ComponentConfig* c = find<T>();
    if (!c)
      throw BadInput("this trial has no '" + std::string(RoleOf<T>::name) + "' role");
    return ctx_.registry->make<T>(*c, ctx);
  }
  // Null when the configuration leaves T's role out.
  template <HasRole T>
  std::unique_ptr<T> make_if_present() const {
    return make_if_present<T>(ctx_);
  }
  template <HasRole T>
  std::unique_ptr<T> make_if_present(const BuildContext& ctx) const {
    return has<T>() ? make<T>(ctx) : nullptr;
  }

  // T's role's parameters, validated against its component's schema (a role an agent reads as
  // a description); nothing when the role is left out.
  template <HasRole T>
  std::optional<ParamSet> params() const {
    const ComponentConfig* c = find<T>();
    if (!c) return std::nullopt;
    return ctx_.registry->validate(std::string(RoleOf<T>::name), *c);
  }

  // Whether T's role's component provides `capability` at its parameters
  // (ComponentInfo::provides): how an agent asks what a component does without naming it.
  template <HasRole T>
  bool provides(std::string_view capability) const {
    const ComponentConfig* c = find<T>();
    if (!c) return false;
    const ComponentInfo& info = ctx_.registry->info(std::string(RoleOf<T>::name), c->type, c->where);
    if (!info.provides) return false;
    const auto p = info.provides(*params<T>());
    return std::find(p.begin(), p.end(), capability) != p.end();
  }

  const BuildContext& context() const { return ctx_; }

 private:
  BuildContext ctx_;
};

}  // namespace erts
