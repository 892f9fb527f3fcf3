// Validation of one cell: each role's component against its schema and its own checks (memoised
// across a design's cells), the agent's role defaults, the roles a configuration must have,
// composition (needs and provides, the roles the agent takes), shaping_gamma against the
// discount; and the text whose hash is the cell's id.
#include <algorithm>
#include <cstdio>

#include "core/budget.hpp"
#include "study/canonical.hpp"
#include "study/manifest_internal.hpp"

namespace erts::study::detail {
namespace {

// For messages: 0.9, not 0.90000000000000002.
std::string short_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.15g", v);
  return buf;
}

// A role's component config as one string (every field, separated by NULs): the key of RoleMemo.
void config_key(const ComponentConfig& c, std::string& key) {
  key.clear();
  auto put = [&](const std::string& t) {
    key += t;
    key += '\0';
  };
  put(c.type);
  put(c.where);
  for (const auto& [k, v] : c.params) {
    put(k);
    put(v.text);
    put(v.where);
  }
}

}  // namespace

// A flat mapping of scalars as raw parameters (component bodies, eval, budget); a sequence of
// scalars is one value, "[a, b]" (a list parameter's text: MlpTorso's widths).
RawParams raw_params(const Node& comp, const std::string& owner, std::string_view skip) {
  RawParams raw;
  for (const auto& [k, v] : comp.map) {
    if (k == skip) continue;
    if (v.kind == Node::Kind::Seq) {
      std::string text = "[";
      for (std::size_t i = 0; i < v.seq.size(); ++i) {
        if (!v.seq[i].is_scalar())
          fail(v.seq[i].where, owner + "." + k + ": a list's elements are single values, got " +
                                   v.seq[i].describe());
        text += (i ? ", " : "") + v.seq[i].text;
      }
      raw[k] = RawValue{text + "]", v.key_where};
      continue;
    }
    if (!v.is_scalar())
      fail(v.key_where, owner + "." + k + ": expected a single value, got " + v.describe());
    raw[k] = RawValue{v.text, v.key_where};
  }
  return raw;
}

// The agent's role defaults (ComponentInfo::role_defaults, as apply_role_defaults applies them
// to a TrialConfig) applied to a cell's view: a role it leaves out becomes the default
// component, a component of the default's type gets the parameters it leaves unset. The nodes
// made are kept in `made` (stable addresses); their places say whose default they are.
void apply_role_defaults(RoleView& view, const ComponentRegistry& reg,
                         std::deque<std::pair<std::string, Node>>& made) {
  const auto agent = std::find_if(view.begin(), view.end(),
                                  [](const RoleEntry& e) { return *e.role == "agent"; });
  if (agent == view.end() || !agent->comp->is_map()) return;
  const Node* type = agent->comp->find("type");
  if (!type || !type->is_scalar() || !reg.has("agent", type->text)) return;
  const ComponentInfo& info = reg.info("agent", type->text);
  auto scalar = [](const std::string& text, const std::string& where) {
    Node n;
    n.kind = Node::Kind::Scalar;
    n.text = text;
    n.where = n.key_where = where;
    return n;
  };
  auto find = [&](const std::string& role) {
    return std::find_if(view.begin(), view.end(), [&](const RoleEntry& e) { return *e.role == role; });
  };
  const auto edits = role_default_edits(
      info,
      [&](const std::string& role) -> std::optional<std::string> {
        const auto it = find(role);
        if (it == view.end()) return std::nullopt;
        const Node* t = it->comp->is_map() ? it->comp->find("type") : nullptr;
        return t && t->is_scalar() ? t->text : std::string();
      },
      [&](const std::string& role, const std::string& key) {
        return find(role)->comp->find(key) != nullptr;
      });
  for (const auto& e : edits) {
    Node comp;
    if (e.add_role) {
      comp.kind = Node::Kind::Map;
      comp.where = comp.key_where = e.where;
      comp.map.emplace_back("type", scalar(e.type, e.where));
    } else {
      comp = *find(e.role)->comp;
    }
    for (const auto& [k, v] : e.params) comp.map.emplace_back(k, scalar(v, e.where));
    made.emplace_back(e.role, std::move(comp));
    const RoleEntry entry{&made.back().first, &made.back().second, false};
    if (e.add_role)
      view.push_back(entry);
    else
      *find(e.role) = entry;
  }
}

RoleView view_of(const Node& cfg) {
  RoleView v;
  v.reserve(cfg.map.size());
  for (const auto& [role, comp] : cfg.map) v.push_back({&role, &comp, false});
  return v;
}

Validated validate_cell(const RoleView& base, const std::string& where, const ComponentRegistry& reg,
                        const envs::EnvRegistry& envs, bool partial, RoleMemo* memo,
                        std::string* hash_text, bool want_config) {
  Validated out;
  std::vector<std::string> own_roles;
  if (!memo || memo->roles.empty()) {
    own_roles = reg.roles();
    own_roles.push_back("env");
    own_roles.push_back("budget");
    if (memo) memo->roles = std::move(own_roles);
  }
  const std::vector<std::string>& roles = memo ? memo->roles : own_roles;
  struct Checked {
    std::string_view role;
    std::string owner;
    const RoleCheck* check;  // owned by the memo, or by `fresh`
    const ComponentInfo* info = nullptr;
    const ParamSet& params() const { return check->params; }
  };
  std::vector<std::shared_ptr<const RoleCheck>>& fresh = out.checks;
  std::vector<Checked> checked;
  checked.reserve(base.size());
  if (hash_text) *hash_text = "{";
  for (const RoleEntry& entry : base) {
    const std::string& role = *entry.role;
    const Node& comp = *entry.comp;
    if (memo && entry.stable) {
      if (auto it = memo->stable.find(&comp); it != memo->stable.end()) {
        const RoleCheck* check = it->second.get();
        if (want_config) {
          out.canonical[role] = check->canonical_json();
          out.config[role] = check->config;
        }
        checked.push_back({role, role == "budget" ? "budget" : role + " " + check->config.type,
                           check, check->info});
        continue;
      }
    }
    if (std::find(roles.begin(), roles.end(), role) == roles.end()) {
      std::string msg = "unknown role '" + role + "'";
      if (auto s = did_you_mean(role, roles)) msg += " (did you mean '" + *s + "'?)";
      fail(comp.key_where, msg + "; roles: " + describe_list(roles));
    }
    if (!comp.is_map())
      fail(comp.where, role + ": expected a component mapping, got " + comp.describe());
    ComponentConfig cc;
    cc.where = comp.key_where;
    const std::string tk(type_key(role));
    if (role != "budget") {
      const Node* t = comp.find(tk);
      if (!t) {
        std::string known = role == "env" ? describe_list(envs.ids()) : describe_list(reg.names(role));
        fail(comp.key_where, role + " needs '" + tk + "' (one of: " + known + ")");
      }
      if (!t->is_scalar()) fail(t->where, role + "." + tk + ": expected a name, got " + t->describe());
      cc.type = t->text;
      cc.where = t->key_where;
    }
    const std::string owner = role == "budget" ? "budget" : role + " " + cc.type;
    cc.params = raw_params(comp, owner, role == "budget" ? "" : tk);
    std::shared_ptr<const RoleCheck> check;
    RoleMemo::Table* table = nullptr;
    if (memo) {
      table = &memo->checks[role];
      if (table->off()) {
        table = nullptr;
      } else {
        config_key(cc, memo->key);
        ++table->lookups;
        if (auto it = table->checks.find(memo->key); it != table->checks.end()) {
          check = it->second;
          ++table->hits;
        }
      }
    }
    if (!check) {
      auto rc = std::make_shared<RoleCheck>();
      if (role == "env") {
        if (!envs.has(cc.type)) {
          std::string msg = "unknown env id '" + cc.type + "'";
          if (auto s = did_you_mean(cc.type, envs.ids())) msg += " (did you mean '" + *s + "'?)";
          fail(cc.where, msg + "; known ids: " + describe_list(envs.ids()));
        }
        const envs::EnvInfo& ei = envs.info(cc.type);
        rc->params = ParamSet::parse(ei.schema, cc.params, owner, cc.where);
        if (ei.provides) rc->env_provides = ei.provides(rc->params);
      } else if (role == "budget") {
        rc->params = ParamSet::parse(budget_schema(), cc.params, owner, cc.where);
        if (rc->params.get_int("env_steps") <= 0 && rc->params.get_int("iterations") <= 0)
          fail(cc.where, "budget: set env_steps or iterations (> 0)");
      } else {
        rc->info = &reg.info(role, cc.type, cc.where);
        rc->params = reg.validate(role, cc);
      }
      rc->settings = rc->params.canonical();
      if (role != "budget") rc->settings.emplace(tk, cc.type);  // a parameter of that name wins
      append_json_object(rc->hash_text, rc->settings, role == "budget" ? "wall_s" : "");
      rc->config = std::move(cc);
      check = std::move(rc);
      if (table) {
        if (table->checks.size() >= RoleMemo::kMaxPerRole) table->checks.clear();
        table->checks.emplace(memo->key, check);
        if (table->off()) table->checks.clear();
      }
    }
    if (memo && entry.stable) memo->stable.emplace(&comp, check);
    if (want_config) {
      out.canonical[role] = check->canonical_json();
      out.config[role] = check->config;
    }
    checked.push_back({role, owner, check.get(), check->info});
    fresh.push_back(std::move(check));
  }
  // The roles by name (a name appears once: the view comes from a mapping).
  std::vector<const Checked*> sorted;
  sorted.reserve(checked.size());
  for (const auto& c : checked) sorted.push_back(&c);
  std::sort(sorted.begin(), sorted.end(),
            [](const Checked* a, const Checked* b) { return a->role < b->role; });
  auto where_of = [&](std::string_view role) -> const std::string& {
    for (const auto& c : checked)
      if (c.role == role) return c.check->config.where;
    return where;
  };
  out.settings.reserve(sorted.size());
  for (const Checked* c : sorted) out.settings.push_back({c->role, &c->check->settings});
  if (hash_text) {
    // nlohmann's dump() of {role: component, ...}: keys in sorted order, no spaces.
    bool first = true;
    for (const Checked* c : sorted) {
      *hash_text += first ? "" : ",";
      append_json_string(*hash_text, std::string(c->role));
      *hash_text += ':';
      *hash_text += c->check->hash_text;
      first = false;
    }
    *hash_text += "}";
  }
  if (partial) return out;
  for (const char* r : {"env", "agent", "budget"})
    if (std::none_of(checked.begin(), checked.end(), [&](const Checked& c) { return c.role == r; }))
      fail(where, std::string("the configuration has no ") + r);

  // Composition: every need of a component is provided by another.
  std::vector<ComposedPart> parts;
  for (const auto& c : checked) parts.push_back({c.owner, c.info, &c.params()});
  if (const auto unmet = unmet_need(parts)) fail(where_of(checked[unmet->part].role), unmet->message);
  // Roles: each one the agent uses, each one it needs present, each of a type it can take.
  for (const auto& c : checked) {
    if (c.role != "agent" || !c.info) continue;
    std::vector<RoleChoice> present;
    for (const Checked* x : sorted)
      present.push_back({std::string(x->role), x->check->config.type,
                         x->info && x->info->provides ? x->info->provides(x->params())
                                                      : x->check->env_provides});
    if (const auto bad = role_misuse(*c.info, c.params(), present))
      fail(bad->where.empty() ? where_of(bad->role) : bad->where, bad->message);
  }
  // Potential-based shaping keeps the optimal policy only with the discount the returns use
  // (Ng, Harada & Russell 1999: F = gamma * phi(s') - phi(s)): the one a component of this
  // configuration declares (ComponentInfo::discount: dqn's gamma, ppo's advantage's, grpo 1).
  const Checked* discounter = nullptr;
  for (const auto& c : checked)
    if (c.info && c.info->discount) discounter = &c;
  for (const auto& c : checked) {
    const auto& can = c.params().canonical();
    auto sg = can.find("shaping_gamma");
    if (sg == can.end() || !discounter) continue;
    auto on = can.find("reward_shaping");
    if (on != can.end() && on->second != "true") continue;
    const ComponentInfo::Discount& d = *discounter->info->discount;
    std::optional<double> gv = d.fixed;
    std::string what = discounter->owner + "'s discount (" + short_number(d.fixed) +
                       ": its returns are undiscounted)";
    if (!d.key.empty()) {
      gv = parse_double(discounter->params().canonical().at(d.key));
      const std::string gw = discounter->params().where(d.key);
      what = discounter->owner + "." + d.key + " (" + short_number(gv.value_or(0)) + ", " +
             (gw.empty() ? where_of(discounter->role) : gw) + ")";
    }
    auto sgv = parse_double(sg->second);
    if (sgv && gv && *sgv != *gv) {
      std::string w = c.params().was_given("shaping_gamma") ? c.params().where("shaping_gamma")
                                                          : where_of(c.role);
      fail(w, c.owner + ".shaping_gamma (" + short_number(*sgv) + ") must equal " + what +
                  ", the discount of this trial's returns, when reward shaping is on "
                  "(potential-based shaping keeps the optimal policy only with that discount)");
    }
  }
  return out;
}

}  // namespace erts::study::detail
