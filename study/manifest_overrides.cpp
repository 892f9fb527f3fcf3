// Overrides: the override rule (a new type replaces a component's subtree, the same type merges
// key by key), paths like temperature.kappa, and conditional overrides ({when, set} lists).
// Design cells and --set both apply them (format: study/manifest.hpp).
#include <string>
#include <vector>

#include "study/manifest.hpp"
#include "study/manifest_internal.hpp"

namespace erts::study {
namespace detail {

std::vector<std::string> split_path(const std::string& path, const std::string& where) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : path) {
    if (c == '.') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  for (const auto& s : out)
    if (s.empty()) fail(where, "bad path '" + path + "': empty segment");
  return out;
}

void deep_merge(Node& dst, const Node& src) {
  if (dst.is_map() && src.is_map()) {
    for (const auto& [k, v] : src.map) {
      Node* d = dst.find(k);
      if (d && d->is_map() && v.is_map())
        deep_merge(*d, v);
      else
        dst.set(k, v);
    }
    return;
  }
  dst = src;
}

namespace {

// `replay: uniform` is {type: uniform}; `env: CartPole-v1` is {id: CartPole-v1}.
Node component_node(const std::string& role, const Node& v) {
  if (!v.is_scalar()) return v;
  Node m;
  m.kind = Node::Kind::Map;
  m.where = v.where;
  m.key_where = v.key_where;
  Node t = v;
  t.key_where = v.where;
  m.map.emplace_back(std::string(type_key(role)), std::move(t));
  return m;
}

const Node* type_of(const std::string& role, const Node& comp) {
  return comp.is_map() ? comp.find(type_key(role)) : nullptr;
}

void set_path(Node& base, const std::vector<std::string>& path, const Node& value) {
  const std::string& role = path[0];
  Node* comp = base.find(role);
  if (path.size() == 1) {
    if (value.is_null()) {  // `world_model: null` removes the role
      base.erase(role);
      return;
    }
    Node v = component_node(role, value);
    if (!v.is_map())
      fail(v.where, role + ": expected a component mapping {" + std::string(type_key(role)) +
                        ": ..., key: value}, got " + v.describe());
    const Node* new_type = type_of(role, v);
    const Node* old_type = comp ? type_of(role, *comp) : nullptr;
    if (!comp || (new_type && old_type && new_type->text != old_type->text))
      base.set(role, v);  // new component, or a new type: the whole subtree is replaced
    else
      deep_merge(*comp, v);
    return;
  }
  if (!comp) {
    Node m;
    m.kind = Node::Kind::Map;
    m.where = m.key_where = value.key_where;
    base.set(role, m);
    comp = base.find(role);
  }
  if (!comp->is_map())
    fail(value.key_where, "cannot set '" + path[1] + "' inside " + role + ", which is " +
                              comp->describe());
  if (path.size() == 2 && path[1] == type_key(role)) {
    const Node* old_type = type_of(role, *comp);
    if (old_type && value.is_scalar() && old_type->text != value.text) {
      Node m;
      m.kind = Node::Kind::Map;
      m.where = m.key_where = value.key_where;
      m.map.emplace_back(path[1], value);
      *comp = std::move(m);
      return;
    }
  }
  Node* cur = comp;
  for (std::size_t i = 1; i + 1 < path.size(); ++i) {
    Node* next = cur->find(path[i]);
    if (!next) {
      Node m;
      m.kind = Node::Kind::Map;
      m.where = m.key_where = value.key_where;
      cur->set(path[i], m);
      next = cur->find(path[i]);
    }
    if (!next->is_map())
      fail(value.key_where, "cannot set '" + path[i + 1] + "' inside '" + path[i] + "', which is " +
                                next->describe());
    cur = next;
  }
  Node* last = cur->find(path.back());
  if (last && last->is_map() && value.is_map())
    deep_merge(*last, value);
  else
    cur->set(path.back(), value);
}

}  // namespace
}  // namespace detail

using namespace detail;

void apply_override(Node& base, const Node& override) {
  if (override.is_null()) return;
  if (!override.is_map())
    fail(override.where, "expected a mapping of overrides (path: value), got " + override.describe());
  for (const auto& [key, v] : override.map) set_path(base, split_path(key, v.key_where), v);
}

std::string_view type_key(std::string_view role) { return role == "env" ? "id" : "type"; }

namespace {
// The value at `path` in a configuration as written (a role's shorthand `replay: uniform` is
// its type); nullptr when the path is not set.
const Node* value_at(const Node& cfg, const std::vector<std::string>& path,
                     const RoleLookup* untouched) {
  const Node* n = untouched ? (*untouched)(path[0], cfg) : cfg.find(path[0]);
  if (!n) return nullptr;
  if (path.size() == 2 && n->is_scalar() && path[1] == type_key(path[0])) return n;
  for (std::size_t i = 1; i < path.size() && n; ++i) n = n->is_map() ? n->find(path[i]) : nullptr;
  return n;
}
}  // namespace

void apply_conditional(Node& cfg, const Node& items, const RoleLookup* roles) {
  bool matched = false;
  std::string seen;
  for (const auto& item : items.seq) {
    bool ok = true;
    if (const Node* when = item.find("when"))
      for (const auto& [key, want] : when->map) {
        const Node* have = value_at(cfg, split_path(key, want.key_where), roles);
        if (!have || !have->is_scalar() || have->text != want.text) {
          ok = false;
          if (seen.find(key + " is") == std::string::npos)
            seen += (seen.empty() ? "" : ", ") + key + " is " +
                    (have ? (have->is_scalar() ? "'" + have->text + "'" : have->describe()) : "not set");
        }
      }
    if (!ok) continue;
    matched = true;
    apply_override(cfg, *item.find("set"));
  }
  if (!matched)
    fail(items.where, items.text + ": no `when` of this conditional override matches the cell (" + seen + ")");
}

}  // namespace erts::study
