// Manifest loading: YAML file -> includes merged -> design expanded -> every cell validated ->
// StudySpec (study/study_spec.hpp). Nothing touches the disk but reading the manifest and its
// includes, so bad input leaves the disk as it was. Every error is a BadInput whose message
// starts with `file:line:col: ` (1-based) or `--set <path>: `.
//
// The code, by idea: study/yaml_node.* (the YAML node tree and its parser),
// study/manifest_includes.cpp (files and includes), study/manifest_overrides.cpp (the override
// rule, paths, conditional overrides), study/manifest_validate.cpp (one cell's validation),
// study/canonical.* (the canonical text, cell and trial ids, the manifest hash) and
// study/manifest.cpp (loading: the top-level blocks and the cells resolved).
//
// ---------------------------------------------------------------------------------------------
// The format
//
//   study: table1-cartpole-dqn            # required; [A-Za-z0-9._-], names out/<study>
//   title: "CartPole-v1 (10,000 steps)"   # optional
//   include: [defaults/dqn.yaml]          # optional; a path or a list of paths
//   base:                                 # role -> component: one complete configuration
//     env: {id: CartPole-v1}              # the env role's type key is `id` (a Gymnasium id)
//     agent: {type: dqn, lr: 1e-3}        # every other role's type key is `type`
//     replay: uniform                     # shorthand for {type: uniform}
//     temperature: {type: erts, kappa: 2.0, tau_min: 0.1, tau_max: 2.0}
//     budget: {env_steps: 10000, wall_s: 600}   # no type; env_steps, iterations, wall_s >= 0
//   design: ...                           # required, see below
//   seeds: 10                             # a count N (seeds 0..N-1) or a list [0, 7, 42]
//   eval: {every: 500, episodes: 10, policy: behaviour}   # or policy: greedy
//   metrics: [peak(eval_return), final(tau)]              # strings, passed to reports/
//   report: {...}                         # any mapping, passed through as JSON
//   slurm: {partition: short, time: "1:00:00", mem: 2G, account: lab}   # optional: sbatch
//                                         # options for `erts run --backend slurm` (--slurm k=v
//                                         # wins); enters neither the manifest hash nor any id
//
// Designs. Each cell is the base with one or more overrides applied; cells run once per seed.
//
//   design: {type: variants, variants: {"Fixed tau=0.1": {temperature: {type: fixed, tau: 0.1}},
//                                       "ERTS kappa=0.5": {temperature.kappa: 0.5},
//                                       "Base": {}}}
//
//   design:                               # grid: the cartesian product of the factors' levels,
//     type: grid                          # first factor slowest; cell label "f1=a,f2=b"
//     factors:
//       temperature.kappa: [0.1, 0.5, 2]  # short form: the factor is a path, levels are values
//       env:                              # long form: named levels, each an override
//         levels: {cartpole: {env: {id: CartPole-v1}}, mcar: {env: {id: MountainCar-v0}}}
//
//   design: {type: full_factorial, factors: ...}   # as grid; every factor needs >= 2 levels
//                                                  # (a factorial experiment: main effects)
//   design:                               # fractional_factorial: two-level factors (low, high:
//     type: fractional_factorial          # first, second level), lettered A, B, ... in listed
//     factors: {agent.lr: [1e-3, 3e-4], torso.width: [64, 128], ...}   # order; the basic
//     generators: {F: ABCDE}              # factors run their full factorial, a generated one
//     accept_aliasing: false              # is the +-1 product of its word (letters or a list of
//                                         # names). `erts explain` prints the defining relation,
//   # resolution and alias chains (study/design.hpp); aliasing two effects report.effects asks
//   # for is an error, a warning with accept_aliasing: true.
//   design:                               # leave_one_out (the paper's Table 4): the full base
//     type: leave_one_out                 # (label "full", every factor "on"), then one cell per
//     factors:                            # factor with only that factor at its off level
//       per_state: {off: {temperature: {type: erts}}}  # label "per_state=off"
//       world_model: {off: {world_model: null}}        # null at a role removes the role
//
// Conditional overrides: a variant or level may instead be a list of {when: {path: value},
// set: {path: value}} (`when` optional); they apply after every plain override of the cell, in
// factor order, and each item whose `when` equals the configuration so far (as written, before
// defaults) applies. A level none of whose items matches is an error. For a factor whose
// meaning depends on another factor's choice:
//     width: {off: [{when: {torso.type: lstm}, set: {torso.hidden: 32}},
//                   {when: {torso.type: mlp},  set: {torso.width: 16}}]}
//
// Overrides (variants, levels, --set) are mappings whose keys are paths relative to base:
// `temperature.kappa: 2.0` sets one key, `temperature: {kappa: 2.0}` does the same through a
// nested mapping. The override rule: an override that names a new type for a component
// (`temperature: {type: fixed, tau: 0.1}`, or `temperature.type: fixed`) replaces the whole
// subtree, dropping kappa & co; one with the same type, or none, merges key by key.
//
// Includes are paths relative to the including file, else to the nearest enclosing manifests/
// folder, else to ./manifests. An included file has the same keys as a manifest (usually only
// `base`, nothing is required) and lies underneath the including one: included files are merged
// in list order, then the including file on top. `base` merges by the override rule, `eval` and
// `report` key by key, any other key of a higher file replaces the lower one's. Cycles are errors.
//
// --set path=value (the value is YAML: `--set temperature={type: fixed, tau: 0.1}` works) is
// applied to every cell after its design override, so it reaches every cell, and where a
// variant sets the same key, --set wins.
//
// Validation (all of it before anything runs): unknown top-level keys, roles, components,
// parameters (did-you-mean), types and ranges (the component's schema), `needs` of each
// component against the `provides` of the others, every `X_min <= X_max` pair of a component,
// `shaping_gamma` equal to the discount the trial's returns use when reward shaping is on (dqn's
// `agent.gamma`, ppo's `advantage.gamma`, 1 for grpo: its returns are undiscounted), a budget
// (env_steps or iterations > 0, none negative), empty designs, duplicate keys/labels, two cells
// resolving to the same configuration.
//
// Ids: a cell's id hashes its canonical config (sorted keys, defaults filled in, budget.wall_s
// left out: a time limit does not change a trial's results); a trial's id hashes (cell id,
// seed). Labels and design order do not enter, so renaming or reordering a variant keeps ids.
// ---------------------------------------------------------------------------------------------
#pragma once
#include <cstddef>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "components/registry.hpp"
#include "envs/registry.hpp"
#include "study/study_spec.hpp"
#include "study/yaml_node.hpp"

namespace erts::study {

// The override rule (see the top of this file): apply `override` (path -> value) to `base`.
void apply_override(Node& base, const Node& override);
// A conditional override (a list of {when: {path: value}, set: {path: value}}): every item
// whose `when` values all equal the configuration's (as written, before defaults) applies its
// `set`, in order; none matching is a BadInput at the list naming what the cell has.
// roles (optional): how a `when` finds a role of the configuration (the loader's cells read the
// roles no override of theirs names from the base in place); default cfg.find(role).
using RoleLookup = std::function<const Node*(const std::string& role, const Node& cfg)>;
void apply_conditional(Node& cfg, const Node& items, const RoleLookup* roles = nullptr);
// The type key of a role: `id` for env, `type` otherwise.
std::string_view type_key(std::string_view role);

// Sizes past which loading stops with a BadInput instead of expanding (process-wide; the fuzz
// targets lower them, fuzz/fuzz_common.hpp). max_values: YAML values after anchors and aliases
// are expanded (a "billion laughs" file; a 180,000-variant manifest written out in full has
// about 540,000; the cap keeps a bomb under ~350 MB and a second). max_cells: cells of a design,
// checked before it is expanded (a grid's product). max_trials: cells x seeds.
struct LoadLimits {
  std::size_t max_values = 1'000'000;
  std::size_t max_cells = 1'000'000;
  std::size_t max_trials = 10'000'000;
};
LoadLimits& load_limits();

// The eval block's schema: every, episodes, policy.
const Schema& eval_schema();

// Everything load_study resolves, for `erts explain`.
struct LoadedStudy {
  StudySpec spec;
  Node base;  // after includes and --set, before any design override
  std::vector<std::string> includes;  // every file read, in the order read (main file last)
};

// How much of each cell load_study_detailed keeps. on_cell sees every cell in design order as it
// is resolved, with its roles' settings; with keep_configs false neither the cell on_cell sees
// nor the cells of the result have a configuration (config and canonical empty; id, label and
// factors kept): `erts explain` of a 180,000-cell design builds no configuration per cell.
// on_cell also gets each role's canonical settings ({type key: type, parameter: canonical
// text}, sorted by key), as the cell's canonical JSON holds them, without building that JSON.
struct RoleSettings {
  std::string_view role;
  const std::map<std::string, std::string>* settings;
};
struct LoadOptions {
  bool keep_configs = true;
  std::function<void(const Cell&, const std::vector<RoleSettings>&)> on_cell;
};

LoadedStudy load_study_detailed(const std::string& path, const std::vector<std::string>& sets,
                                std::optional<int> seeds_override,
                                const ComponentRegistry& components,
                                const envs::EnvRegistry& envs, const LoadOptions& options = {});

StudySpec load_study(const std::string& path, const std::vector<std::string>& sets,
                     std::optional<int> seeds_override, const ComponentRegistry& components,
                     const envs::EnvRegistry& envs);

// With the process-wide registries (component_registry(), env_registry()); in its own file
// (study/manifest_default.cpp) so that code passing its own registries does not link them.
StudySpec load_study(const std::string& path, const std::vector<std::string>& sets = {},
                     std::optional<int> seeds_override = std::nullopt);

}  // namespace erts::study
