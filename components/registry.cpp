#include "components/registry.hpp"

#include <algorithm>

namespace erts {

std::string describe_list(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s.empty() ? "nothing" : s;
}

std::optional<UnmetNeed> unmet_need(const std::vector<ComposedPart>& parts) {
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const ComposedPart& c = parts[i];
    if (!c.info || !c.info->needs) continue;
    for (const auto& need : c.info->needs(*c.params)) {
      std::vector<std::string> providers;
      bool ok = false;
      for (std::size_t j = 0; j < parts.size(); ++j) {
        const ComposedPart& o = parts[j];
        if (j == i || !o.info || !o.info->provides) continue;
        const auto p = o.info->provides(*o.params);
        if (std::find(p.begin(), p.end(), need) != p.end()) ok = true;
        if (!p.empty()) providers.push_back(o.owner + " provides " + describe_list(p));
      }
      if (!ok)
        return UnmetNeed{i, c.owner + " needs '" + need +
                                "', which no component of this configuration provides (" +
                                (providers.empty() ? std::string("none provides anything")
                                                   : describe_list(providers)) +
                                ")"};
    }
  }
  return std::nullopt;
}

bool RoleChoice::has(std::string_view capability) const {
  return std::find(provides.begin(), provides.end(), capability) != provides.end();
}

std::optional<RoleMisuse> role_misuse(const ComponentInfo& agent, const ParamSet& agent_params,
                                      const std::vector<RoleChoice>& roles_present) {
  auto has = [](const std::vector<std::string>& v, const std::string& x) {
    return std::find(v.begin(), v.end(), x) != v.end();
  };
  for (const RoleChoice& c : roles_present) {
    const std::string& r = c.role;
    const std::string& type = c.type;
    if (r == "agent" || r == "budget") continue;
    // The env is not one of the agent's component roles: its uses and role types do not name it.
    const bool component = r != "env";
    if (component && !agent.uses.empty() && !has(agent.uses, r))
      return RoleMisuse{r, "role '" + r + "' is not used by agent " + agent.name +
                               ", so it would change nothing (agent " + agent.name +
                               " uses: " + describe_list(agent.uses) + "); remove it", ""};
    const auto t = agent.role_types.find(r);
    if (component && t != agent.role_types.end() && !has(t->second, type))
      return RoleMisuse{r, "agent " + agent.name + " cannot take " + r + " " + type +
                               " (it takes " + r + ": " + describe_list(t->second) + ")", ""};
    // What the agent needs of the role's choice. An env that declares nothing is not refused
    // here (the agent still checks its action space when it builds).
    const auto need = agent.role_needs.find(r);
    if (need != agent.role_needs.end() && !c.has(need->second) && (component || !c.provides.empty()))
      return RoleMisuse{r, "agent " + agent.name + " cannot take " + r + " " + type + " (it takes " +
                               (component ? "a " : "an ") + r + " that provides " + need->second +
                               "; " + type + " provides " + describe_list(c.provides) +
                               ": erts list " + (component ? "components" : "envs") + ")", ""};
  }
  std::vector<std::string> present;
  for (const auto& c : roles_present) present.push_back(c.role);
  for (const auto& r : agent.required_roles)
    if (!has(present, r))
      return RoleMisuse{"agent", "agent " + agent.name + " needs a '" + r +
                                     "' role (its components: erts list components)", ""};
  if (agent.check_roles) return agent.check_roles(agent_params, roles_present);
  return std::nullopt;
}

std::string role_default_where(const std::string& agent, const RoleDefault& d) {
  return "default of agent " + agent + (d.source.empty() ? "" : " (" + d.source + ")");
}

std::vector<RoleDefaultEdit> role_default_edits(
    const ComponentInfo& agent,
    const std::function<std::optional<std::string>(const std::string& role)>& present,
    const std::function<bool(const std::string& role, const std::string& key)>& has_key) {
  std::vector<RoleDefaultEdit> edits;
  for (const auto& [role, d] : agent.role_defaults) {
    RoleDefaultEdit e{role, false, d.type, {}, role_default_where(agent.name, d)};
    const std::optional<std::string> type = present(role);
    if (!type) {
      e.add_role = true;
      e.params = d.params;
    } else {
      if (!d.when_written || *type != d.type) continue;
      for (const auto& kv : d.params)
        if (!has_key(role, kv.first)) e.params.push_back(kv);
      if (e.params.empty()) continue;
    }
    edits.push_back(std::move(e));
  }
  return edits;
}

void apply_role_defaults(TrialConfig& cfg, const ComponentRegistry& reg) {
  const auto agent = cfg.find("agent");
  if (agent == cfg.end() || !reg.has("agent", agent->second.type)) return;
  const auto edits = role_default_edits(
      reg.info("agent", agent->second.type),
      [&](const std::string& role) -> std::optional<std::string> {
        const auto it = cfg.find(role);
        if (it == cfg.end()) return std::nullopt;
        return it->second.type;
      },
      [&](const std::string& role, const std::string& key) {
        return cfg.at(role).params.count(key) > 0;
      });
  for (const auto& e : edits) {
    if (e.add_role) cfg.emplace(e.role, ComponentConfig{e.type, e.where, {}});
    for (const auto& [k, v] : e.params) cfg.at(e.role).params.emplace(k, RawValue{v, e.where});
  }
}

bool ComponentRegistry::has(const std::string& role, const std::string& name) const {
  return std::any_of(entries_.begin(), entries_.end(), [&](const Entry& e) {
    return e.info.role == role && e.info.name == name;
  });
}

std::vector<std::string> ComponentRegistry::roles() const {
  std::vector<std::string> out;
  for (const auto& e : entries_)
    if (std::find(out.begin(), out.end(), e.info.role) == out.end()) out.push_back(e.info.role);
  return out;
}

std::vector<std::string> ComponentRegistry::names(const std::string& role) const {
  std::vector<std::string> out;
  for (const auto& e : entries_)
    if (e.info.role == role) out.push_back(e.info.name);
  return out;
}

std::vector<const ComponentInfo*> ComponentRegistry::all() const {
  std::vector<const ComponentInfo*> out;
  for (const auto& e : entries_) out.push_back(&e.info);
  return out;
}

const ComponentRegistry::Entry& ComponentRegistry::entry(const std::string& role,
                                                         const std::string& name,
                                                         const std::string& where) const {
  for (const auto& e : entries_)
    if (e.info.role == role && e.info.name == name) return e;
  auto known = names(role);
  std::string msg = (where.empty() ? std::string("manifest") : where) + ": unknown " + role +
                    " '" + name + "'";
  if (known.empty()) {
    msg += "; no component has role '" + role + "'";
  } else {
    if (auto s = did_you_mean(name, known)) msg += " (did you mean '" + *s + "'?)";
    msg += "; known:";
    for (const auto& k : known) msg += " " + k;
  }
  throw BadInput(msg);
}

const ComponentInfo& ComponentRegistry::info(const std::string& role, const std::string& name,
                                             const std::string& where) const {
  return entry(role, name, where).info;
}

ParamSet ComponentRegistry::validate(const std::string& role, const ComponentConfig& c) const {
  const Entry& e = entry(role, c.type, c.where);
  ParamSet p = ParamSet::parse(e.info.schema, c.params, role + " " + c.type, c.where);
  if (e.info.check) e.info.check(p);
  return p;
}

const ComponentRegistry& component_registry() {
  static const ComponentRegistry reg = [] {
    ComponentRegistry r;
    register_all_components(r);
    return r;
  }();
  return reg;
}

}  // namespace erts
