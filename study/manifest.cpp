// Loading a study: --set and --seeds, the manifest with its includes, the top-level blocks
// (study, title, seeds, eval, metrics, report, slurm), the design expanded and each cell resolved
// (overrides applied, role defaults, validated, its id), and the manifest hash.
#include "study/manifest.hpp"

#include <algorithm>
#include <cctype>
#include <deque>
#include <filesystem>
#include <unordered_map>
#include <unordered_set>

#include "core/budget.hpp"
#include "core/error.hpp"
#include "study/canonical.hpp"
#include "study/design.hpp"
#include "study/manifest_internal.hpp"

namespace erts::study {
namespace fs = std::filesystem;
using namespace detail;

namespace {

std::vector<std::uint64_t> parse_seeds(const Node& n) {
  std::vector<std::uint64_t> out;
  if (n.is_scalar()) {
    auto c = parse_int(n.text);
    if (!c || *c < 1 || *c > 1000000)
      fail(n.where, "seeds: expected a count >= 1 or a list of seeds, got '" + n.text + "'");
    for (std::int64_t s = 0; s < *c; ++s) out.push_back(static_cast<std::uint64_t>(s));
  } else if (n.kind == Node::Kind::Seq && !n.seq.empty()) {
    std::unordered_set<std::uint64_t> seen;
    for (const auto& e : n.seq) {
      auto s = e.is_scalar() ? parse_int(e.text) : std::nullopt;
      if (!s || *s < 0) fail(e.where, "seeds: a seed is an integer >= 0, got " + e.describe());
      auto u = static_cast<std::uint64_t>(*s);
      if (!seen.insert(u).second) fail(e.where, "seeds: duplicate seed " + e.text);
      out.push_back(u);
    }
  } else {
    fail(n.where, "seeds: expected a count >= 1 or a non-empty list of seeds, got " + n.describe());
  }
  return out;
}

EvalSpec parse_eval(const Node* n) {
  EvalSpec e;
  if (!n || n->is_null()) return e;
  if (!n->is_map()) fail(n->where, "eval: expected a mapping {every, episodes, policy}, got " + n->describe());
  ParamSet p = ParamSet::parse(eval_schema(), raw_params(*n, "eval", ""), "eval", n->where);
  e.every = p.get_int("every");
  e.episodes = static_cast<int>(p.get_int("episodes"));
  e.greedy = p.get_string("policy") == "greedy";
  return e;
}

bool valid_study_name(const std::string& s) {
  if (s.empty() || s[0] == '.' || s[0] == '-') return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-';
  });
}

}  // namespace

LoadLimits& load_limits() {
  static LoadLimits limits;
  return limits;
}

namespace {
// (Designated initialisers of ParamSpec trip -Wmissing-field-initializers on GCC 12.)
ParamSpec spec(std::string name, ParamType type, std::string def, std::optional<double> lo,
               std::string doc, std::vector<std::string> choices = {}) {
  ParamSpec p;
  p.name = std::move(name);
  p.type = type;
  p.def = std::move(def);
  p.lo = lo;
  p.doc = std::move(doc);
  p.choices = std::move(choices);
  return p;
}
}  // namespace

const Schema& eval_schema() {
  static const Schema s = {
      spec("every", ParamType::Int, "500", 0.0, "env steps between evaluation points (0: none)"),
      spec("episodes", ParamType::Int, "10", 1.0, "episodes per evaluation point"),
      spec("policy", ParamType::Enum, "behaviour", std::nullopt,
           "behaviour: the training policy at its current tau; greedy: argmax",
           {"behaviour", "greedy"}),
  };
  return s;
}

LoadedStudy load_study_detailed(const std::string& path, const std::vector<std::string>& sets,
                                std::optional<int> seeds_override,
                                const ComponentRegistry& components,
                                const envs::EnvRegistry& envs, const LoadOptions& options) {
  // Parse --set first: a malformed flag is reported before the manifest is read.
  std::vector<Node> set_overrides;
  for (const auto& s : sets) {
    auto [key, value] = split_assignment(s);
    const std::string where = "--set " + key;
    Node v;
    try {
      v = parse_text(value, where, where);
    } catch (const YamlSyntaxError& e) {
      fail(where, "bad value '" + value + "': " + e.msg);
    }
    set_origin(v, where);
    split_path(key, where);
    Node ov;
    ov.kind = Node::Kind::Map;
    ov.where = ov.key_where = where;
    ov.map.emplace_back(key, std::move(v));
    set_overrides.push_back(std::move(ov));
  }
  if (seeds_override && *seeds_override < 1)
    throw BadInput("--seeds " + std::to_string(*seeds_override) + ": expected a count >= 1");

  Loader loader;
  Node top = loader.load(fs::path(path), path, "");
  const std::string file_where = path + ":1:1";

  LoadedStudy out;
  StudySpec& spec = out.spec;
  spec.manifest_path = path;
  spec.manifest_text = loader.main_text;
  out.includes = loader.read;

  const Node* name = top.find("study");
  if (!name) fail(file_where, "the manifest needs 'study: <name>'");
  if (!name->is_scalar() || !valid_study_name(name->text))
    fail(name->where, "study: expected a name of letters, digits, '.', '_' and '-' (it names "
                      "out/<study>), got " + name->describe());
  spec.name = name->text;
  if (const Node* t = top.find("title")) {
    if (!t->is_scalar()) fail(t->where, "title: expected text, got " + t->describe());
    spec.title = t->text;
  }
  const Node* base = top.find("base");
  if (!base) fail(file_where, "the manifest needs 'base:' (role -> component)");
  out.base = *base;
  for (const auto& ov : set_overrides) apply_override(out.base, ov);
  // The base is a configuration too: a value every cell overrides (kappa: -1) is still an error.
  validate_cell(view_of(out.base), base->key_where, components, envs, /*partial=*/true);

  if (seeds_override) {
    for (int s = 0; s < *seeds_override; ++s) spec.seeds.push_back(static_cast<std::uint64_t>(s));
  } else {
    const Node* seeds = top.find("seeds");
    if (!seeds) fail(file_where, "the manifest needs 'seeds:' (a count, or a list of seeds)");
    spec.seeds = parse_seeds(*seeds);
  }
  spec.eval = parse_eval(top.find("eval"));
  spec.metrics = nlohmann::json::array();
  if (const Node* m = top.find("metrics"); m && !m->is_null()) {
    if (m->kind != Node::Kind::Seq) fail(m->where, "metrics: expected a list, got " + m->describe());
    for (const auto& e : m->seq) {
      if (!e.is_scalar() || e.text.empty())
        fail(e.where, "metrics: expected a metric expression like peak(eval_return), got " + e.describe());
      spec.metrics.push_back(e.text);
    }
  }
  spec.report = nlohmann::json::object();
  if (const Node* r = top.find("report"); r && !r->is_null()) {
    if (!r->is_map()) fail(r->where, "report: expected a mapping, got " + r->describe());
    spec.report = to_json(*r);
  }

  // `slurm:` (sbatch options for --backend slurm): where a study runs, not what it computes, so
  // it enters neither the manifest hash nor any trial id.
  if (const Node* sl = top.find("slurm"); sl && !sl->is_null()) {
    if (!sl->is_map())
      fail(sl->where, "slurm: expected a mapping of sbatch options (partition: ..., time: ...), got " +
                          sl->describe());
    for (const auto& [k, v] : sl->map) {
      if (!v.is_scalar() || v.text.find('\n') != std::string::npos)
        fail(v.where, "slurm." + k + ": expected one line of text, got " + v.describe());
      spec.slurm[k] = v.text;
    }
  }

  const Node* design = top.find("design");
  if (!design) fail(file_where, "the manifest needs 'design:' (variants, full_factorial, fractional_factorial, leave_one_out or grid)");
  std::vector<DesignCell> cells = expand_design(*design);
  if (cells.size() > load_limits().max_trials / spec.seeds.size())
    fail(design->key_where, "the study has " + std::to_string(cells.size()) + " cells x " +
                                std::to_string(spec.seeds.size()) + " seeds, more than " +
                                std::to_string(load_limits().max_trials) +
                                " trials; refusing to expand it");
  {
    DesignNotes notes = design_notes(*design, spec.report);
    spec.design_notes = std::move(notes.lines);
    spec.design_warnings = std::move(notes.warnings);
  }

  std::unordered_map<std::string, std::size_t> seen;  // cell id -> index in spec.cells
  seen.reserve(cells.size());
  spec.cells.reserve(cells.size());
  RoleMemo memo;
  std::string hash_text;
  std::deque<std::pair<std::string, Node>> made;  // a cell's role defaults (apply_role_defaults)
  // A cell copies only the roles its overrides name (an override's key starts with its role);
  // the others it reads from the base in place.
  std::unordered_set<std::string_view> touched;
  auto touch = [&](const Node& ov) {
    if (!ov.is_map()) return;  // apply_override reports it
    for (const auto& [key, v] : ov.map) touched.insert(std::string_view(key).substr(0, key.find('.')));
  };
  const RoleLookup lookup = [&](const std::string& role, const Node& cfg) -> const Node* {
    return touched.count(role) ? cfg.find(role) : base->find(role);
  };
  const bool want_config = options.keep_configs;
  for (auto& dc : cells) {
    touched.clear();
    for (const auto& ov : dc.overrides) {
      if (ov->kind != Node::Kind::Seq) {
        touch(*ov);
        continue;
      }
      for (const auto& item : ov->seq)
        if (const Node* set = item.find("set")) touch(*set);
    }
    for (const auto& ov : set_overrides) touch(ov);
    Node cfg;
    cfg.kind = Node::Kind::Map;
    cfg.where = base->where;
    cfg.key_where = base->key_where;
    for (const auto& [role, comp] : base->map)
      if (touched.count(role)) cfg.map.emplace_back(role, comp);
    for (const auto& ov : dc.overrides)
      if (ov->kind != Node::Kind::Seq) apply_override(cfg, *ov);
    for (const auto& ov : dc.overrides)
      if (ov->kind == Node::Kind::Seq) apply_conditional(cfg, *ov, &lookup);
    for (const auto& ov : set_overrides) apply_override(cfg, ov);
    // The roles in the base's order (each the cell's copy where it has one), then those the
    // cell added, in the order it added them.
    RoleView view;
    view.reserve(base->map.size() + cfg.map.size());
    for (const auto& entry : base->map) {
      const std::string& role = entry.first;
      if (!touched.count(role)) view.push_back({&role, &entry.second, true});
      else if (const auto it = std::find_if(cfg.map.begin(), cfg.map.end(),
                                            [&](const auto& e) { return e.first == role; });
               it != cfg.map.end())
        view.push_back({&it->first, &it->second, false});
    }
    for (const auto& [role, comp] : cfg.map)
      if (!base->find(role)) view.push_back({&role, &comp, false});
    made.clear();
    apply_role_defaults(view, components, made);
    Validated v = validate_cell(view, base->key_where, components, envs, false, &memo, &hash_text,
                                want_config);
    Cell c;
    c.id = hash_hex(hash_text);
    if (auto [it, fresh] = seen.emplace(c.id, spec.cells.size()); !fresh)
      fail(dc.overrides.empty() ? design->key_where : dc.overrides.front()->key_where,
           "cells '" + spec.cells[it->second].label + "' and '" + dc.label +
               "' resolve to the same configuration");
    c.label = std::move(dc.label);
    c.factors = std::move(dc.factors);
    c.config = std::move(v.config);
    c.canonical = std::move(v.canonical);
    if (options.on_cell) options.on_cell(c, v.settings);
    if (!options.keep_configs) {
      c.config.clear();
      c.canonical = nullptr;
    }
    dc.overrides.clear();
    spec.cells.push_back(std::move(c));
  }
  // wall_s of the resolved base (after --set); cells share it (a study-wide limit).
  if (const Node* b = out.base.find("budget"); b && b->is_map())
    spec.wall_s = ParamSet::parse(budget_schema(), raw_params(*b, "budget", ""), "budget", b->key_where)
                      .get_double("wall_s");

  spec.manifest_hash = manifest_hash(spec);
  return out;
}

StudySpec load_study(const std::string& path, const std::vector<std::string>& sets,
                     std::optional<int> seeds_override, const ComponentRegistry& components,
                     const envs::EnvRegistry& envs) {
  return load_study_detailed(path, sets, seeds_override, components, envs).spec;
}

}  // namespace erts::study
