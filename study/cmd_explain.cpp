// `erts explain MANIFEST [--set path=value]... [--seeds N]`: the resolved study, without
// training or writing anything: every cell (id, label, factor levels, the settings in which
// cells differ), every trial (id, cell, seed), and the resolved base with where each value
// was set.
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <set>

#include "reports/report.hpp"
#include "study/cli.hpp"
#include "study/manifest.hpp"
#include "study/suite.hpp"

namespace erts::cli {
namespace {

using study::Node;

void print_table(const std::vector<std::vector<std::string>>& rows, std::ostream& out) {
  std::vector<std::size_t> w;
  for (const auto& r : rows) {
    w.resize(std::max(w.size(), r.size()), 0);
    for (std::size_t i = 0; i < r.size(); ++i) w[i] = std::max(w[i], r[i].size());
  }
  for (const auto& r : rows) {
    std::string line = "  ";
    for (std::size_t i = 0; i < r.size(); ++i)
      line += r[i] + (i + 1 < r.size() ? std::string(w[i] - r[i].size() + 2, ' ') : "");
    out << line << "\n";
  }
}

std::string factors_text(const std::map<std::string, std::string>& f) {
  std::string s;
  for (const auto& [k, v] : f) s += (s.empty() ? "" : " ") + k + "=" + v;
  return s.empty() ? "-" : s;
}

// role.key -> canonical value, flattened.
std::map<std::string, std::string> flatten(const nlohmann::json& canonical) {
  std::map<std::string, std::string> out;
  for (const auto& [role, comp] : canonical.items())
    for (const auto& [k, v] : comp.items()) {
      // Canonical numbers are exact (%.17g); show them as a reader wrote them.
      std::string text = v.get<std::string>();
      if (auto d = parse_double(text)) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.15g", *d);
        text = buf;
      }
      out[role + "." + k] = text;
    }
  return out;
}

void print_node(const Node& n, std::ostream& out, int depth) {
  const std::string pad(static_cast<std::size_t>(2 * depth), ' ');
  for (const auto& [k, v] : n.map) {
    if (v.is_map()) {
      out << pad << k << ":\n";
      print_node(v, out, depth + 1);
      continue;
    }
    std::string value = v.is_scalar() ? v.text : v.is_null() ? "~" : "[...]";
    std::string line = pad + k + ": " + value;
    out << line << std::string(line.size() < 40 ? 40 - line.size() : 1, ' ') << "# " << v.key_where
        << "\n";
  }
}

}  // namespace

void print_explain(const study::LoadedStudy& loaded, std::ostream& out) {
  const study::StudySpec& s = loaded.spec;
  auto trials = s.trials();
  out << "study    " << s.name << (s.title.empty() ? "" : ": " + reports::with_run_counts(s.title, s.seeds.size())) << "\n";
  out << "files    ";
  for (std::size_t i = 0; i < loaded.includes.size(); ++i)
    out << (i ? ", " : "") << loaded.includes[i];
  out << "\n";
  out << "hash     " << s.manifest_hash << "\n";
  out << "trials   " << s.cells.size() << " cells x " << s.seeds.size() << " seeds = "
      << trials.size() << "\n";
  out << "eval     every " << s.eval.every << " env steps, " << s.eval.episodes << " episodes, "
      << (s.eval.greedy ? "greedy" : "behaviour") << " policy\n";
  if (s.wall_s > 0) out << "limit    " << s.wall_s << " s wall per trial\n";
  if (!s.design_notes.empty()) {
    out << "\n";
    for (const auto& l : s.design_notes) out << l << "\n";
  }

  // The settings in which the cells differ, so that each cell reads as its difference.
  std::vector<std::map<std::string, std::string>> flat;
  std::set<std::string> keys;
  for (const auto& c : s.cells) {
    flat.push_back(flatten(c.canonical));
    for (const auto& [k, v] : flat.back()) keys.insert(k);
  }
  std::vector<std::string> varying;
  for (const auto& k : keys) {
    std::optional<std::string> first;
    bool differs = false;
    for (const auto& f : flat) {
      auto it = f.find(k);
      std::string v = it == f.end() ? "-" : it->second;
      if (!first) first = v;
      else if (*first != v) differs = true;
    }
    if (differs) varying.push_back(k);
  }

  out << "\ncells\n";
  std::vector<std::vector<std::string>> rows = {{"cell", "label", "factors", "settings that differ"}};
  for (std::size_t i = 0; i < s.cells.size(); ++i) {
    std::string d;
    for (const auto& k : varying) {
      auto it = flat[i].find(k);
      if (it != flat[i].end()) d += (d.empty() ? "" : " ") + k + "=" + it->second;
    }
    rows.push_back({s.cells[i].id, s.cells[i].label, factors_text(s.cells[i].factors), d.empty() ? "-" : d});
  }
  print_table(rows, out);

  out << "\ntrials\n";
  rows = {{"trial", "cell", "label", "factors", "seed"}};
  for (const auto& t : trials)
    rows.push_back({t.id, t.cell->id, t.cell->label, factors_text(t.cell->factors), std::to_string(t.seed)});
  print_table(rows, out);

  out << "\nbase (after includes and --set; defaults are filled in per cell)\n";
  print_node(loaded.base, out, 1);
}

Command add_explain_command(CLI::App& app) {
  struct Args {
    std::string manifest;
    std::vector<std::string> sets;
    int seeds = 0;
  };
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand(
      "explain", "Print the resolved trial table (cells, factor levels, seeds, ids); trains and writes nothing");
  sub->add_option("MANIFEST", a->manifest, "the study manifest (YAML)")->required();
  sub->add_option("--set", a->sets, "override a path of the base: key.path=value (repeatable)");
  auto* seeds = sub->add_option("--seeds", a->seeds, "use seeds 0..N-1 instead of the manifest's")
                    ->check(at_least_one());
  return {sub, [a, seeds] {
            std::optional<int> n;
            if (seeds->count() > 0) n = a->seeds;
            // A suite explains each of its studies in turn.
            auto suite = study::load_suite(a->manifest);
            std::vector<std::string> manifests =
                suite ? suite->studies : std::vector<std::string>{a->manifest};
            for (std::size_t i = 0; i < manifests.size(); ++i) {
              if (suite)
                std::cout << (i ? "\n" : "") << "== suite " << suite->name << ", study "
                          << (i + 1) << "/" << manifests.size() << ": " << manifests[i] << "\n";
              auto loaded = study::load_study_detailed(manifests[i], a->sets, n,
                                                       component_registry(), envs::env_registry());
              print_explain(loaded, std::cout);
            }
            return 0;
          }};
}

}  // namespace erts::cli
