#include "study/design.hpp"

#include <algorithm>
#include <cstdio>

#include "core/error.hpp"
#include "core/trial_log.hpp"

namespace erts::study {
namespace {

const std::vector<std::string> kDesignTypes = {"variants", "full_factorial", "leave_one_out",
                                               "grid"};

[[noreturn]] void fail(const std::string& where, const std::string& msg) {
  throw BadInput(where + ": " + msg);
}

// An override must be a mapping (path -> value) or null (no change).
Node as_override(const Node& n, const std::string& what) {
  if (n.is_null()) {
    Node empty;
    empty.kind = Node::Kind::Map;
    empty.where = n.where;
    empty.key_where = n.key_where;
    return empty;
  }
  if (!n.is_map())
    fail(n.where, what + ": expected a mapping of overrides (path: value), got " + n.describe());
  return n;
}

struct Level {
  std::string label;
  Node override;
};
struct Factor {
  std::string name;
  std::string where;
  std::vector<Level> levels;
};

// A grid / full_factorial factor: `path: [v1, v2]` or `name: {levels: {label: override}}`.
Factor parse_factor(const std::string& name, const Node& n) {
  Factor f{name, n.key_where, {}};
  if (n.kind == Node::Kind::Seq) {
    for (const auto& v : n.seq) {
      if (!v.is_scalar())
        fail(v.where, "factor '" + name + "': a level of the short form is a single value, got " +
                          v.describe() + " (use {levels: {label: override}} for more)");
      for (const auto& l : f.levels)
        if (l.label == v.text) fail(v.where, "factor '" + name + "': duplicate level '" + v.text + "'");
      Node ov;
      ov.kind = Node::Kind::Map;
      ov.where = v.where;
      ov.key_where = v.where;
      Node value = v;
      value.key_where = v.where;
      ov.map.emplace_back(name, std::move(value));
      f.levels.push_back({v.text, std::move(ov)});
    }
  } else if (n.is_map()) {
    for (const auto& [k, v] : n.map)
      if (k != "levels")
        fail(v.key_where, "factor '" + name + "': unknown key '" + k +
                              "' (a factor is a list of values or {levels: {label: override}})");
    const Node* levels = n.find("levels");
    if (!levels || !levels->is_map())
      fail(n.where, "factor '" + name + "': expected {levels: {label: override}}");
    for (const auto& [label, ov] : levels->map)
      f.levels.push_back({label, as_override(ov, "factor '" + name + "' level '" + label + "'")});
  } else {
    fail(n.where, "factor '" + name + "': expected a list of values or {levels: {label: override}}, got " +
                      n.describe());
  }
  if (f.levels.empty()) fail(n.where, "factor '" + name + "' has no levels");
  return f;
}

std::vector<DesignCell> expand_product(const std::vector<Factor>& factors) {
  std::vector<DesignCell> cells(1);
  for (const auto& f : factors) {
    std::vector<DesignCell> next;
    for (const auto& c : cells)
      for (const auto& l : f.levels) {
        DesignCell d = c;
        d.label += (d.label.empty() ? "" : ",") + f.name + "=" + l.label;
        d.factors[f.name] = l.label;
        d.overrides.push_back(l.override);
        next.push_back(std::move(d));
      }
    cells = std::move(next);
  }
  return cells;
}

}  // namespace

std::vector<DesignCell> expand_design(const Node& design) {
  if (!design.is_map())
    fail(design.where, "design: expected a mapping {type: variants | full_factorial | leave_one_out "
                       "| grid, ...}, got " + design.describe());
  const Node* type = design.find("type");
  if (!type || !type->is_scalar())
    fail(design.where, "design needs a type: variants | full_factorial | leave_one_out | grid");
  const std::string& t = type->text;
  if (std::find(kDesignTypes.begin(), kDesignTypes.end(), t) == kDesignTypes.end()) {
    std::string msg = "unknown design type '" + t + "'";
    if (auto s = did_you_mean(t, kDesignTypes)) msg += " (did you mean '" + *s + "'?)";
    fail(type->where, msg + "; known: variants full_factorial leave_one_out grid");
  }
  const std::string body = t == "variants" ? "variants" : "factors";
  for (const auto& [k, v] : design.map)
    if (k != "type" && k != body) {
      std::string msg = "design type " + t + " takes 'type' and '" + body + "', not '" + k + "'";
      if (auto s = did_you_mean(k, {"type", body})) msg += " (did you mean '" + *s + "'?)";
      fail(v.key_where, msg);
    }
  const Node* items = design.find(body);
  if (!items || items->is_null() || (items->is_map() && items->map.empty()))
    fail(items ? items->where : design.where, "empty design: " + t + " needs at least one entry in '" +
                                                  body + "'");
  if (!items->is_map())
    fail(items->where, "design " + body + ": expected a mapping, got " + items->describe());

  std::vector<DesignCell> cells;
  if (t == "variants") {
    for (const auto& [label, ov] : items->map) {
      if (label.empty()) fail(ov.key_where, "a variant needs a non-empty label");
      cells.push_back({label, {}, {as_override(ov, "variant '" + label + "'")}});
    }
  } else if (t == "leave_one_out") {
    DesignCell full{"full", {}, {}};
    std::vector<DesignCell> singles;
    for (const auto& [name, f] : items->map) {
      if (!f.is_map() || !f.find("off"))
        fail(f.where, "leave_one_out factor '" + name + "': expected {off: override}, got " + f.describe());
      for (const auto& [k, v] : f.map)
        if (k != "off")
          fail(v.key_where, "leave_one_out factor '" + name + "': unknown key '" + k + "' (only 'off')");
      full.factors[name] = "on";
      singles.push_back({name + "=off", {}, {as_override(*f.find("off"), "factor '" + name + "' off")}});
      singles.back().factors[name] = "off";
    }
    for (auto& s : singles)
      for (const auto& [name, level] : full.factors) s.factors.emplace(name, level);
    cells.push_back(std::move(full));
    for (auto& s : singles) cells.push_back(std::move(s));
  } else {
    std::vector<Factor> factors;
    for (const auto& [name, f] : items->map) {
      factors.push_back(parse_factor(name, f));
      if (t == "full_factorial" && factors.back().levels.size() < 2)
        fail(f.key_where, "full_factorial factor '" + name + "' needs at least 2 levels (use grid "
                          "for a single one)");
    }
    cells = expand_product(factors);
  }
  return cells;
}

std::string hash_hex(const std::string& text) {
  Digest d;
  d.add(text);
  // FNV-1a's last bytes barely reach the high bits ("seed=0" and "seed=1" would share most
  // digits); MurmurHash3's fmix64 finaliser spreads every input bit over the whole id.
  std::uint64_t h = d.value();
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdULL;
  h ^= h >> 33;
  h *= 0xc4ceb9fe1a85ec53ULL;
  h ^= h >> 33;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string trial_id(const std::string& cell_id, std::uint64_t seed) {
  return hash_hex(cell_id + "/seed=" + std::to_string(seed));
}

std::vector<Trial> StudySpec::trials() const {
  std::vector<Trial> out;
  out.reserve(cells.size() * seeds.size());
  for (const auto& c : cells)
    for (auto s : seeds) out.push_back({trial_id(c.id, s), &c, s});
  return out;
}

}  // namespace erts::study
