// The parts the manifest's files share (study/manifest*.cpp), not part of its API: the error
// function, the override primitives, the include loader and the per-cell validation.
#pragma once
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "components/registry.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/params.hpp"
#include "envs/registry.hpp"
#include "study/manifest.hpp"

namespace erts::study::detail {

[[noreturn]] inline void fail(const std::string& where, const std::string& msg) {
  throw BadInput(where + ": " + msg);
}

// ---------------------------------------------------------------------------------------------
// Overrides (study/manifest_overrides.cpp)

// "a.b.c" -> {a, b, c}; an empty segment is a BadInput at `where`.
std::vector<std::string> split_path(const std::string& path, const std::string& where);
// `src` merged into `dst` key by key, mappings recursively; anything else replaces.
void deep_merge(Node& dst, const Node& src);

// ---------------------------------------------------------------------------------------------
// Includes (study/manifest_includes.cpp)

// Reads a manifest and, recursively, its includes (a cycle is a BadInput), merged into one
// top-level mapping: the included files in list order, the including file on top.
struct Loader {
  // The canonical paths of the files being loaded (the cycle check), and their names.
  std::vector<std::filesystem::path> stack;
  std::vector<std::string> stack_names;
  std::vector<std::string> read;
  std::string main_text;

  // `display` names the file in messages; `from` is the place of the include that names it
  // (empty for the main file).
  Node load(const std::filesystem::path& file, const std::string& display,
            const std::string& from);
};

// ---------------------------------------------------------------------------------------------
// Validation (study/manifest_validate.cpp)

// A flat mapping of scalars as raw parameters (component bodies, eval, budget); a sequence of
// scalars is one value, "[a, b]" (a list parameter's text: MlpTorso's widths).
RawParams raw_params(const Node& comp, const std::string& owner, std::string_view skip);

// One role's checked component: a pure function of (role, ComponentConfig), so a design's cells
// reuse it where a role is as in an earlier cell (most roles of most cells).
struct RoleCheck {
  ComponentConfig config;
  const ComponentInfo* info = nullptr;
  ParamSet params;
  std::map<std::string, std::string> settings;  // {type key: type, param: canonical text, ...}
  std::string hash_text;  // the settings as nlohmann's dump() of them, without budget.wall_s
  std::vector<std::string> env_provides;  // env only: what its registration declares it offers
  // The settings as JSON, built the first time a cell keeps its configuration.
  mutable std::optional<nlohmann::json> canonical;
  const nlohmann::json& canonical_json() const {
    if (!canonical) {
      nlohmann::json j = nlohmann::json::object();
      for (const auto& [k, v] : settings) j[k] = v;
      canonical = std::move(j);
    }
    return *canonical;
  }
};

struct RoleMemo {
  // role -> config_key -> its check; a role's table is emptied past kMaxPerRole entries (a
  // design where every cell has its own temperature would otherwise keep them all).
  // A role that found nothing in its first kGiveUpAfter lookups is no longer memoised (every
  // cell has its own: the lookups and the kept checks only cost; a cell's check then dies with
  // it, and the allocator reuses its memory at once).
  static constexpr std::size_t kMaxPerRole = 1024;
  static constexpr std::size_t kGiveUpAfter = 4096;
  struct Table {
    std::unordered_map<std::string, std::shared_ptr<const RoleCheck>> checks;
    std::size_t lookups = 0, hits = 0;
    bool off() const { return lookups >= kGiveUpAfter && hits == 0; }
  };
  std::map<std::string, Table, std::less<>> checks;
  // A role no override of the cell touches is the base's own node, the same in every cell: its
  // check is found by the node's address (no key to build).
  std::unordered_map<const Node*, std::shared_ptr<const RoleCheck>> stable;
  std::vector<std::string> roles;  // the known roles (the registry's, env, budget), once
  std::string key;  // scratch
};

struct Validated {
  TrialConfig config;
  nlohmann::json canonical;
  std::vector<RoleSettings> settings;  // by role name; into `checks` and the view's keys
  std::vector<std::shared_ptr<const RoleCheck>> checks;  // the roles' checks made for this cell
};

// A cell's configuration as validate_cell reads it: its roles in order, each the base's own node
// (stable: no override of the cell touches the role) or the cell's copy of it.
struct RoleEntry {
  const std::string* role;
  const Node* comp;
  bool stable = false;
};
using RoleView = std::vector<RoleEntry>;

// The agent's role defaults (ComponentInfo::role_defaults, as apply_role_defaults applies them
// to a TrialConfig) applied to a cell's view: a role it leaves out becomes the default
// component, a component of the default's type gets the parameters it leaves unset. The nodes
// made are kept in `made` (stable addresses); their places say whose default they are.
void apply_role_defaults(RoleView& view, const ComponentRegistry& reg,
                         std::deque<std::pair<std::string, Node>>& made);

// The view of a whole configuration, every role the configuration's own.
RoleView view_of(const Node& cfg);

// One configuration checked against the registries (the first problem is a BadInput).
// partial: the manifest's base, which cells complete: every role present is checked (known role,
// known type, every parameter's name, type and range), but not that the configuration is whole
// nor how its parts compose (a cell may add or replace a role).
// memo: the checked roles of earlier cells (updated); hash_text: set to the text whose hash is the
// cell's id (the canonical JSON without budget.wall_s, as nlohmann's dump() prints it).
// want_config: fill the result's config and canonical JSON (else only the checks and hash_text).
Validated validate_cell(const RoleView& base, const std::string& where, const ComponentRegistry& reg,
                        const envs::EnvRegistry& envs, bool partial = false,
                        RoleMemo* memo = nullptr, std::string* hash_text = nullptr,
                        bool want_config = true);

}  // namespace erts::study::detail
