// `erts list [components|envs]`: every registered name with its parameters (name, type,
// default, range, doc), as aligned columns.
#include <algorithm>
#include <iostream>
#include <memory>

#include "components/registry.hpp"
#include "envs/registry.hpp"
#include "study/cli.hpp"
#include "study/env_protocol.hpp"

namespace erts::cli {
namespace {

std::string range_of(const ParamSpec& p) {
  if (p.type == ParamType::Enum) {
    std::string s;
    for (const auto& c : p.choices) s += (s.empty() ? "" : " | ") + c;
    return s;
  }
  std::string s;
  if (p.lo && p.hi)
    s = (p.lo_open ? "(" : "[") + format_double(*p.lo) + ", " + format_double(*p.hi) +
        (p.hi_open ? ")" : "]");
  else if (p.lo)
    s = (p.lo_open ? "> " : ">= ") + format_double(*p.lo);
  else if (p.hi)
    s = (p.hi_open ? "< " : "<= ") + format_double(*p.hi);
  return s.empty() ? "-" : s;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

void print_schema_table(const Schema& schema, std::ostream& out, const std::string& indent) {
  if (schema.empty()) {
    out << indent << "(no parameters)\n";
    return;
  }
  std::vector<std::vector<std::string>> rows = {{"name", "type", "default", "range", "doc"}};
  for (const auto& p : schema)
    rows.push_back({p.name, std::string(to_string(p.type)), p.required ? "(required)" : p.def,
                    range_of(p), p.doc});
  std::vector<std::size_t> w(4, 0);
  for (const auto& r : rows)
    for (std::size_t i = 0; i < 4; ++i) w[i] = std::max(w[i], r[i].size());
  for (const auto& r : rows) {
    out << indent;
    for (std::size_t i = 0; i < 4; ++i) out << r[i] << std::string(w[i] - r[i].size() + 2, ' ');
    out << r[4] << "\n";
  }
}

void print_component_list(const ComponentRegistry& reg, std::ostream& out) {
  auto roles = reg.roles();
  if (roles.empty()) {
    out << "no components registered\n";
    return;
  }
  std::sort(roles.begin(), roles.end());
  for (const auto& role : roles) {
    out << role << "\n";
    for (const auto& name : reg.names(role)) {
      const ComponentInfo& c = reg.info(role, name);
      out << "  " << name;
      if (!c.alias_of.empty()) out << " (alias of " << c.alias_of << ")";
      out << ": " << c.doc << "\n";
      // needs / provides at the defaults (they may depend on the parameters).
      bool defaults_complete = std::none_of(c.schema.begin(), c.schema.end(),
                                            [](const ParamSpec& p) { return p.required; });
      if (defaults_complete && (c.needs || c.provides)) {
        ParamSet p = ParamSet::parse(c.schema, {}, role + " " + name);
        if (c.needs && !c.needs(p).empty()) out << "    needs (at defaults): " << join(c.needs(p)) << "\n";
        if (c.provides && !c.provides(p).empty())
          out << "    provides (at defaults): " << join(c.provides(p)) << "\n";
      }
      print_schema_table(c.schema, out, "    ");
    }
    out << "\n";
  }
}

Command add_list_command(CLI::App& app) {
  auto what = std::make_shared<std::string>("components");
  auto* sub = app.add_subcommand("list", "List registered components or envs with their parameters");
  sub->add_option("what", *what, "components | envs (default: components)")
      ->check(CLI::IsMember({"components", "envs"}));
  return {sub, [what] {
            if (*what == "envs")
              print_env_list(envs::env_registry(), std::cout);
            else
              print_component_list(component_registry(), std::cout);
            return 0;
          }};
}

}  // namespace erts::cli
