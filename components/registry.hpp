// The component registry: every pluggable class registered by its manifest name under a role
// (agent, torso, replay, temperature, ...), with its parameter schema, its doc line, what it
// needs and what it provides (composition rules, checked before any training starts), and a
// typed factory.
//
// A new component touches three places (docs/architecture.md, Components and the registry): its files, one registration line in
// components/register_all.cpp (register_all_components), its test.
//
//   reg.add<Temperature>({.role = "temperature", .name = "fixed", .doc = "...",
//                         .schema = {{.name = "tau", .def = "1.0", .lo = 0.0, .lo_open = true,
//                                     .doc = "temperature"}}},
//                        [](const ParamSet& p, const BuildContext&) {
//                          return std::make_unique<FixedTemperature>(p.get_double("tau")); });
#pragma once
#include <any>
#include <functional>
#include <map>
#include <optional>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "components/role_of.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/params.hpp"

namespace erts {

class ComponentRegistry;

// What a factory may know besides its own parameters: the env's spaces, the full trial config
// and the trial's registry (an agent builds its torso/replay/temperature from them, a per-state
// temperature its world model and uncertainty net: Roles, components/roles.hpp).
struct BuildContext {
  int obs_dim = 0;
  int n_actions = 0;           // Discrete(n); 0 for Box actions
  int action_dim = 0;          // Box actions
  const TrialConfig* config = nullptr;
  const ComponentRegistry* registry = nullptr;
};

// A role of a configuration, its component type and what that component provides at its
// parameters (ComponentInfo::provides), for the agents' role rules: a rule asks what a component
// provides (a torso that is "recurrent"), not which component it is.
struct RoleChoice {
  std::string role, type;
  std::vector<std::string> provides;
  bool has(std::string_view capability) const;
};
struct RoleMisuse {
  std::string role;     // the offending role ("agent" for a missing required one)
  std::string message;
  std::string where;    // a more precise place than the role's, when known (file:line:col)
};

// An agent's default for one of its roles (ComponentInfo::role_defaults).
struct RoleDefault {
  std::string type;  // the component used when the role is left out
  // Parameters (key, value as a manifest writes it) given to the default component, and, with
  // when_written, to a component of `type` the manifest writes without them (ppo: torso mlp
  // means tanh however it is written; grpo: only a torso left out is tanh).
  std::vector<std::pair<std::string, std::string>> params;
  std::string source;  // where the default comes from ("CleanRL ppo.py's networks")
  bool when_written = true;
};

struct ComponentInfo {
  std::string role;
  std::string name;
  std::string doc;
  Schema schema;
  // Signals or capabilities this component needs from the others in the trial (e.g. temperature
  // erts with signal td_error needs "td_error"), and those it provides (agent dqn provides
  // "td_error"). May depend on the parameters.
  std::function<std::vector<std::string>(const ParamSet&)> needs;
  std::function<std::vector<std::string>(const ParamSet&)> provides;
  std::string alias_of;  // non-empty for an alias (erts_variance -> erts)
  // The discount of the trial's returns, declared by the one component that sets it (dqn's
  // gamma, ppo's advantage's gamma; grpo's returns are undiscounted sums: 1). What rules about
  // "the discount" (a potential-based shaping's own) compare with, under every agent.
  struct Discount {
    std::string key;     // the parameter that holds it; "" when it is fixed
    double fixed = 1.0;  // its value when key is ""
  };
  std::optional<Discount> discount;
  // Rules across keys that a per-key range cannot say (tau_min <= tau_max). Throws BadInput
  // whose message starts with the place of the offending key (ParamSet::where). Run by
  // validate() and make(), so a bad combination is rejected before any training starts.
  std::function<void(const ParamSet&)> check;
  // Agents only: the roles the agent reads besides env, agent and budget (`uses`), and those
  // of them it cannot run without (`required_roles`). A role in a configuration that its agent
  // does not use would change nothing (two cells with identical digests): an error. An agent
  // that declares no `uses` (a test's probe) takes any role.
  std::vector<std::string> uses, required_roles;
  // Agents only: for a role, the component types the agent can take (a role not listed takes
  // any), e.g. dqn: torso {mlp} (no recurrent path), replay {uniform, prioritized}.
  std::map<std::string, std::vector<std::string>> role_types;
  // Agents only: for a role, a capability its component must provide (ComponentInfo::provides),
  // e.g. dqn: torso "feedforward" (components/torso/torso.hpp): any torso that builds such a
  // network, so that a new one needs no edit here. For the env, what its registration declares
  // (envs::EnvInfo::provides): dqn, grpo and reinforce need "discrete_actions".
  std::map<std::string, std::string> role_needs;
  // Agents only: what the agent uses for a role the configuration leaves out, and the
  // parameters it gives a component of that type which the configuration leaves unset (ppo:
  // torso mlp with tanh, CleanRL's networks). Applied when a cell is resolved (the manifest
  // loader) and to every configuration a trial is built from (apply_role_defaults), so that
  // they are part of the canonical configuration, `erts explain` and the trial id: a manifest
  // that omits them and one that writes them out name the same trial.
  std::map<std::string, RoleDefault> role_defaults;
  // Agents only: rules across the agent's parameters and the other roles' types (ppo with an
  // lstm torso: num_envs a multiple of num_minibatches).
  std::function<std::optional<RoleMisuse>(const ParamSet&, const std::vector<RoleChoice>&)>
      check_roles;
};

// "a, b, c", or "nothing" for an empty list (for messages).
std::string describe_list(const std::vector<std::string>& v);

// The composition rule, in one place for the manifest loader (which reports it at the
// component's file:line before anything runs) and for run_trial, which checks a configuration
// that did not come through the loader (erts verify, tests) before it builds the agent, under
// every agent: every need of a part must be provided by another part of the same configuration.
struct ComposedPart {
  std::string owner;  // e.g. "temperature erts"
  const ComponentInfo* info = nullptr;
  const ParamSet* params = nullptr;
};
struct UnmetNeed {
  std::size_t part;     // index of the part whose need is unmet
  std::string message;  // "<owner> needs '<signal>', which no component ... provides (...)"
};
std::optional<UnmetNeed> unmet_need(const std::vector<ComposedPart>& parts);

// The role rule, in one place for the loader and for run_trial: every role of a configuration
// (but env, agent, budget) is one its agent uses, of a type it can take, every role it
// requires is present, and the agent's own check_roles passes. Returns the offending role and
// the message, or nothing.
std::optional<RoleMisuse> role_misuse(const ComponentInfo& agent, const ParamSet& agent_params,
                                      const std::vector<RoleChoice>& roles_present);

// What an agent's role defaults (ComponentInfo::role_defaults) change in a configuration, decided
// in this one place for every representation of one (a TrialConfig here, the manifest loader's
// YAML view): a role the configuration leaves out gets the default component (add_role), and a
// component of the default's type (left out, or written when the default applies
// when_written) the default's parameters it leaves unset. `present(role)` says whether the
// configuration has the role and of which type; `has_key(role, key)` whether it sets the key.
struct RoleDefaultEdit {
  std::string role;
  bool add_role = false;  // the role is left out: add it as `type`
  std::string type;
  std::vector<std::pair<std::string, std::string>> params;  // keys to add, with their values
  std::string where;  // role_default_where: whose default, from where
};
std::vector<RoleDefaultEdit> role_default_edits(
    const ComponentInfo& agent,
    const std::function<std::optional<std::string>(const std::string& role)>& present,
    const std::function<bool(const std::string& role, const std::string& key)>& has_key);

// The agent's role defaults (ComponentInfo::role_defaults) applied to a configuration: a role
// it leaves out gets the default component, a component of the default's type the parameters
// it leaves unset. Each value applied is marked in its `where` as "default of agent NAME
// (SOURCE)". A configuration without an agent, or with an unknown one, is left as it is (its
// validation reports it).
void apply_role_defaults(TrialConfig& cfg, const ComponentRegistry& reg);
// The `where` of a value applied by apply_role_defaults.
std::string role_default_where(const std::string& agent, const RoleDefault& d);

class ComponentRegistry {
 public:
  template <class T>
  using Factory = std::function<std::unique_ptr<T>(const ParamSet&, const BuildContext&)>;

  // A T is registered under the role bound to T (RoleOf<T>), where one is bound.
  template <class T>
  void add(ComponentInfo info, Factory<T> make) {
    if constexpr (HasRole<T>)
      if (info.role != RoleOf<T>::name)
        throw std::logic_error("component " + info.role + " " + info.name + " registered as " +
                               std::string(RoleOf<T>::name));
    for (const auto& e : entries_)
      if (e.info.role == info.role && e.info.name == info.name)
        throw std::logic_error("component registered twice: " + info.role + " " + info.name);
    entries_.push_back({std::move(info), std::any(std::move(make))});
  }

  bool has(const std::string& role, const std::string& name) const;
  std::vector<std::string> roles() const;
  std::vector<std::string> names(const std::string& role) const;
  std::vector<const ComponentInfo*> all() const;
  // Throws BadInput "<where>: unknown <role> '<name>' (did you mean '...'?); known: ...".
  const ComponentInfo& info(const std::string& role, const std::string& name,
                            const std::string& where = "") const;

  // Validate a component config against its schema (BadInput with file:line:col on error).
  ParamSet validate(const std::string& role, const ComponentConfig& c) const;

  // The component `c` of T's role (RoleOf<T>), built as a T.
  template <HasRole T>
  std::unique_ptr<T> make(const ComponentConfig& c, const BuildContext& ctx) const {
    return make<T>(std::string(RoleOf<T>::name), c, ctx);
  }
  template <class T>
  std::unique_ptr<T> make(const std::string& role, const ComponentConfig& c,
                          const BuildContext& ctx) const {
    if constexpr (HasRole<T>)
      if (role != RoleOf<T>::name)
        throw std::logic_error("a " + std::string(RoleOf<T>::name) + " built from role " + role);
    const Entry& e = entry(role, c.type, c.where);
    ParamSet p = ParamSet::parse(e.info.schema, c.params, role + " " + c.type, c.where);
    if (e.info.check) e.info.check(p);
    const auto* f = std::any_cast<Factory<T>>(&e.factory);
    if (!f) throw std::logic_error("component " + role + " " + c.type + " built as wrong type");
    return (*f)(p, ctx);
  }

 private:
  struct Entry {
    ComponentInfo info;
    std::any factory;
  };
  const Entry& entry(const std::string& role, const std::string& name,
                     const std::string& where) const;
  std::vector<Entry> entries_;
};

// Every component of the project, registered explicitly (components/register_all.cpp).
void register_all_components(ComponentRegistry& reg);
// The process-wide registry (built on first use).
const ComponentRegistry& component_registry();

}  // namespace erts
