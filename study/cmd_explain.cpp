// `erts explain MANIFEST [--set path=value]... [--seeds N]`: the resolved study, without
// training or writing anything: every cell (id, label, factor levels, the settings in which
// cells differ), every trial (id, cell, seed), and the resolved base with where each value
// was set.
#include <algorithm>
#include <cstdint>
#include <limits>
#include <unordered_map>
#include <cstdio>
#include <iostream>
#include <iterator>
#include <map>
#include <memory>
#include <optional>
#include <set>

#include "components/registry.hpp"
#include "reports/report.hpp"
#include "study/cli.hpp"
#include "study/manifest.hpp"
#include "study/suite.hpp"

namespace erts::cli {
namespace {

using study::Node;

// Rows are produced twice by `row(i, cells)` (i < n): once for the column widths, once to print,
// so that a 180,000-row table is never held whole.
template <class RowFn>
void print_table(std::size_t n, RowFn&& row, std::ostream& out) {
  std::vector<std::size_t> w;
  std::vector<std::string> r;
  for (std::size_t j = 0; j < n; ++j) {
    r.clear();
    row(j, r);
    w.resize(std::max(w.size(), r.size()), 0);
    for (std::size_t i = 0; i < r.size(); ++i) w[i] = std::max(w[i], r[i].size());
  }
  std::string line;
  for (std::size_t j = 0; j < n; ++j) {
    r.clear();
    row(j, r);
    line = "  ";
    for (std::size_t i = 0; i < r.size(); ++i) {
      line += r[i];
      if (i + 1 < r.size()) line.append(w[i] - r[i].size() + 2, ' ');
    }
    line += '\n';
    out << line;
  }
}

std::string factors_text(const std::map<std::string, std::string>& f) {
  std::string s;
  for (const auto& [k, v] : f) s += (s.empty() ? "" : " ") + k + "=" + v;
  return s.empty() ? "-" : s;
}

// Every cell's settings (its canonical config flattened: role.key -> the value as a reader wrote
// it, canonical numbers %.17g shown %.15g), interned: keys and values are held once, a cell is
// one small vector of value ids, so a 180,000-cell study needs no configuration per cell.
class CellSettings {
 public:
  void add(const nlohmann::json& canonical) {
    std::vector<std::uint32_t> row(names_.size(), kAbsent);
    for (const auto& [role, comp] : canonical.items())
      for (const auto& [k, v] : comp.items()) put(row, role, k, v.get<std::string>());
    rows_.push_back(std::move(row));
  }
  // The same from the loader's per-role settings (no JSON built).
  void add(const std::vector<study::RoleSettings>& roles) {
    std::vector<std::uint32_t> row(names_.size(), kAbsent);
    for (const auto& r : roles)
      for (const auto& [k, v] : *r.settings) put(row, r.role, k, v);
    rows_.push_back(std::move(row));
  }

  // The settings in which the cells differ, sorted by name: a key differs when its value ("-"
  // where a cell lacks it) is not the same in every cell.
  std::vector<std::uint32_t> varying() const {
    const std::uint32_t dash = dash_id();
    std::vector<std::uint32_t> first(names_.size(), dash);
    std::vector<bool> differs(names_.size(), false);
    for (std::size_t i = 0; i < rows_.size(); ++i)
      for (std::size_t k = 0; k < names_.size(); ++k) {
        const std::uint32_t v = k < rows_[i].size() && rows_[i][k] != kAbsent ? rows_[i][k] : dash;
        if (i == 0) first[k] = v;
        else if (v != first[k]) differs[k] = true;
      }
    std::vector<std::uint32_t> out;
    for (std::uint32_t k = 0; k < names_.size(); ++k)
      if (differs[k]) out.push_back(k);
    std::sort(out.begin(), out.end(), [&](auto a, auto b) { return names_[a] < names_[b]; });
    return out;
  }

  // The values `name` ("role.key") takes in any cell, sorted.
  std::set<std::string> values_of(const std::string& name) const {
    std::set<std::string> out;
    const auto k = std::find(names_.begin(), names_.end(), name);
    if (k == names_.end()) return out;
    const auto i = static_cast<std::size_t>(k - names_.begin());
    for (const auto& row : rows_)
      if (i < row.size() && row[i] != kAbsent) out.insert(values_[row[i]]);
    return out;
  }

  // "key=value ..." of cell i over `keys` (those the cell has).
  std::string text(std::size_t i, const std::vector<std::uint32_t>& keys) const {
    std::string d;
    for (std::uint32_t k : keys)
      if (k < rows_[i].size() && rows_[i][k] != kAbsent)
        d += (d.empty() ? "" : " ") + names_[k] + "=" + values_[rows_[i][k]];
    return d;
  }

 private:
  static constexpr std::uint32_t kAbsent = std::numeric_limits<std::uint32_t>::max();

  void put(std::vector<std::uint32_t>& row, std::string_view role, const std::string& k,
           const std::string& v) {
    auto r = ids_.find(role);
    if (r == ids_.end()) r = ids_.emplace(std::string(role), Keys{}).first;
    auto& keys = r->second;
    auto it = keys.find(k);
    if (it == keys.end()) {
      it = keys.emplace(k, static_cast<std::uint32_t>(names_.size())).first;
      names_.push_back(std::string(role) + "." + k);
    }
    if (it->second >= row.size()) row.resize(it->second + 1, kAbsent);
    row[it->second] = value_id(v);
  }

  std::uint32_t value_id(const std::string& canonical_text) {
    if (auto it = by_canonical_.find(canonical_text); it != by_canonical_.end()) return it->second;
    std::string text = canonical_text;
    if (auto d = parse_double(text)) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.15g", *d);
      text = buf;
    }
    auto [it, fresh] = by_text_.emplace(text, static_cast<std::uint32_t>(values_.size()));
    if (fresh) values_.push_back(text);
    by_canonical_.emplace(canonical_text, it->second);
    return it->second;
  }
  std::uint32_t dash_id() const {
    auto it = by_text_.find("-");
    return it == by_text_.end() ? kAbsent - 1 : it->second;
  }

  std::vector<std::string> names_;  // key id -> "role.key"
  using Keys = std::map<std::string, std::uint32_t, std::less<>>;
  std::map<std::string, Keys, std::less<>> ids_;  // role -> key -> key id
  std::vector<std::string> values_;  // value id -> text as shown
  std::unordered_map<std::string, std::uint32_t> by_text_, by_canonical_;
  std::vector<std::vector<std::uint32_t>> rows_;  // cell -> key id -> value id (or kAbsent)
};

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

void print_explain(const study::LoadedStudy& loaded, const CellSettings& settings,
                   std::ostream& out) {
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
  const study::EvalSpec default_eval;
  const bool eval_default = s.eval.every == default_eval.every &&
                            s.eval.episodes == default_eval.episodes &&
                            s.eval.greedy == default_eval.greedy;
  if (s.eval.every == 0)
    out << "eval     none (eval: {every: 0})\n";
  else
    out << "eval     every " << s.eval.every << " env steps, " << s.eval.episodes << " episodes, "
        << (s.eval.greedy ? "greedy" : "behaviour") << " policy"
        << (eval_default ? " (erts's default protocol: eval: {every: 0} turns it off, and its "
                           "episodes cost CPU beside the training)"
                         : "")
        << "\n";
  if (s.wall_s > 0) out << "limit    " << s.wall_s << " s wall per trial\n";
  if (!s.design_notes.empty()) {
    out << "\n";
    for (const auto& l : s.design_notes) out << l << "\n";
  }

  // The settings in which the cells differ, so that each cell reads as its difference.
  const std::vector<std::uint32_t> varying = settings.varying();

  out << "\ncells\n";
  print_table(
      s.cells.size() + 1,
      [&](std::size_t j, std::vector<std::string>& r) {
        if (j == 0) {
          r = {"cell", "label", "factors", "settings that differ"};
          return;
        }
        const study::Cell& c = s.cells[j - 1];
        std::string d = settings.text(j - 1, varying);
        r = {c.id, c.label, factors_text(c.factors), d.empty() ? "-" : d};
      },
      out);

  out << "\ntrials\n";
  print_table(
      trials.size() + 1,
      [&](std::size_t j, std::vector<std::string>& r) {
        if (j == 0) {
          r = {"trial", "cell", "label", "factors", "seed"};
          return;
        }
        const study::Trial& t = trials[j - 1];
        r = {t.id, t.cell->id, t.cell->label, factors_text(t.cell->factors), std::to_string(t.seed)};
      },
      out);

  out << "\nbase (after includes and --set; defaults are filled in per cell)\n";
  print_node(loaded.base, out, 1);

  // What each agent of the study gives a role its cells leave out (part of their ids).
  bool header = false;
  for (const auto& a : settings.values_of("agent.type")) {
    if (!component_registry().has("agent", a)) continue;
    for (const auto& [role, d] : component_registry().info("agent", a).role_defaults) {
      if (!header) out << "\nrole defaults (applied where a cell leaves the role or key out)\n";
      header = true;
      out << "  agent " << a << ": " << role << " " << d.type;
      for (const auto& [k, v] : d.params) out << ", " << k << " " << v;
      out << (d.source.empty() ? "" : "  # " + d.source) << "\n";
    }
  }
  // Defaults the cells run with that depart from the reference their component names
  // (ParamSpec::departs): what a reader comparing with that reference must know.
  header = false;
  for (const auto& role : component_registry().roles())
    for (const auto& type : settings.values_of(role + ".type")) {
      if (!component_registry().has(role, type)) continue;
      for (const auto& p : component_registry().info(role, type).schema) {
        if (p.departs.empty()) continue;
        const auto values = settings.values_of(role + "." + p.name);
        if (!values.count(p.def)) continue;
        if (!header)
          out << "\ndefaults that depart from the reference the component names (set them to "
                 "run the reference's algorithm)\n";
        header = true;
        out << "  " << role << " " << type << ": " << p.name << " " << p.def << "  # " << p.departs
            << "\n";
      }
    }
}

}  // namespace

void print_explain(const study::LoadedStudy& loaded, std::ostream& out) {
  CellSettings settings;
  for (const auto& c : loaded.spec.cells) settings.add(c.canonical);
  print_explain(loaded, settings, out);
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
              // The cells' settings are collected as they are resolved; the cells then keep no
              // configuration (a 180,000-cell design in a few hundred MB).
              CellSettings settings;
              study::LoadOptions options;
              options.keep_configs = false;
              options.on_cell = [&](const study::Cell&, const std::vector<study::RoleSettings>& roles) {
                settings.add(roles);
              };
              auto loaded = study::load_study_detailed(manifests[i], a->sets, n, component_registry(),
                                                       envs::env_registry(), options);
              print_explain(loaded, settings, std::cout);
            }
            return 0;
          }};
}

}  // namespace erts::cli
