// `erts list [components|envs] [--format text|markdown]`: every registered name with its
// parameters (name, type, default, range, doc) and an agent's role defaults, as aligned
// columns, or as the Markdown of docs/components.md.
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

// What a component needs and provides at its defaults (they may depend on the parameters), as
// lists ("" for none, or when a parameter has no default).
std::pair<std::string, std::string> at_defaults(const ComponentInfo& c) {
  const bool complete = std::none_of(c.schema.begin(), c.schema.end(),
                                     [](const ParamSpec& p) { return p.required; });
  if (!complete || (!c.needs && !c.provides)) return {};
  const ParamSet p = ParamSet::parse(c.schema, {}, c.role + " " + c.name);
  return {c.needs ? join(c.needs(p)) : "", c.provides ? join(c.provides(p)) : ""};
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
                    range_of(p), p.departs.empty() ? p.doc : p.doc + " [departs from the reference: " + p.departs + "]"});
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
      const auto [needs, provides] = at_defaults(c);
      if (!needs.empty()) out << "    needs (at defaults): " << needs << "\n";
      if (!provides.empty()) out << "    provides (at defaults): " << provides << "\n";
      for (const auto& [r, d] : c.role_defaults) {
        out << "    default " << r << ": " << d.type;
        for (const auto& [k, v] : d.params) out << ", " << k << " " << v;
        if (!d.params.empty() && !d.when_written) out << " (when " << r << " is left out)";
        out << (d.source.empty() ? "" : " (" + d.source + ")") << "\n";
      }
      print_schema_table(c.schema, out, "    ");
    }
    out << "\n";
  }
}

namespace {

// A table cell of Markdown: no pipe may end the cell early.
std::string md(const std::string& s) {
  std::string r;
  for (char c : s) {
    if (c == '|') r += '\\';
    r += c;
  }
  return r;
}

void markdown_schema(const Schema& schema, std::ostream& out) {
  if (schema.empty()) {
    out << "No parameters.\n\n";
    return;
  }
  out << "| parameter | type | default | range | doc |\n|---|---|---|---|---|\n";
  for (const auto& p : schema)
    out << "| `" << p.name << "` | " << to_string(p.type) << " | "
        << (p.required ? "(required)" : "`" + md(p.def) + "`") << " | " << md(range_of(p)) << " | "
        << md(p.departs.empty() ? p.doc : p.doc + ". Departs from the reference: " + p.departs) << " |\n";
  out << "\n";
}

}  // namespace

void print_components_markdown(const ComponentRegistry& reg, const envs::EnvRegistry& envs,
                               std::ostream& out) {
  out << "# Components\n\n"
         "Every registered component and env: its parameters, types, defaults, ranges and where "
         "each default comes from, and what an agent uses for a role a manifest leaves out. "
         "Generated from the registry by `erts list components --format markdown > "
         "docs/components.md`; `make test` checks that this file is what the registry prints.\n\n";
  auto roles = reg.roles();
  std::sort(roles.begin(), roles.end());
  for (const auto& role : roles) {
    out << "## " << role << "\n\n";
    for (const auto& name : reg.names(role)) {
      const ComponentInfo& c = reg.info(role, name);
      out << "### " << role << " " << name << "\n\n" << md(c.doc);
      if (!c.alias_of.empty()) out << " (alias of " << c.alias_of << ")";
      out << "\n\n";
      const auto [needs, provides] = at_defaults(c);
      if (!needs.empty()) out << "- needs (at its defaults): " << needs << "\n";
      if (!provides.empty()) out << "- provides (at its defaults): " << provides << "\n";
      if (!c.uses.empty()) out << "- roles it uses: " << join(c.uses) << "\n";
      if (!c.required_roles.empty()) out << "- roles it needs: " << join(c.required_roles) << "\n";
      for (const auto& [r, d] : c.role_defaults) {
        out << "- a manifest without `" << r << "` gets " << r << " " << d.type;
        for (const auto& [k, v] : d.params) out << ", " << k << " " << v;
        out << (d.params.empty() || !d.when_written ? "" : " (also where it writes " + r + " " + d.type + " without them)")
            << (d.source.empty() ? "" : ": " + d.source) << "\n";
      }
      out << "\n";
      markdown_schema(c.schema, out);
    }
  }
  out << "## env\n\n";
  for (const auto& id : envs.ids()) {
    const auto& info = envs.info(id);
    out << "### env " << id << "\n\n" << md(info.doc) << "\n\n";
    markdown_schema(info.schema, out);
  }
}

Command add_list_command(CLI::App& app) {
  auto what = std::make_shared<std::string>("components");
  auto format = std::make_shared<std::string>("text");
  auto* sub = app.add_subcommand("list", "List registered components or envs with their parameters");
  sub->add_option("what", *what, "components | envs (default: components)")
      ->check(CLI::IsMember({"components", "envs"}));
  sub->add_option("--format", *format,
                  "text (aligned columns, default) or markdown (components and envs: "
                  "docs/components.md)")
      ->check(CLI::IsMember({"text", "markdown"}));
  return {sub, [what, format] {
            if (*format == "markdown")
              print_components_markdown(component_registry(), envs::env_registry(), std::cout);
            else if (*what == "envs")
              print_env_list(envs::env_registry(), std::cout);
            else
              print_component_list(component_registry(), std::cout);
            return 0;
          }};
}

}  // namespace erts::cli
