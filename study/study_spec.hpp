// The seam between manifest loading (study/manifest.*) and running (study/runner.*,
// study/scheduler.*): a fully resolved, validated study. Built by load_study(); nothing is
// written to disk while building it, so bad input leaves the disk untouched.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/config.hpp"

namespace erts::study {

struct EvalSpec {
  std::int64_t every = 500;   // env steps between evaluation points (0: no evaluation)
  int episodes = 10;
  bool greedy = false;        // policy: behaviour (false) | greedy (true)
};

// One design cell: a complete configuration under a label; run once per seed.
struct Cell {
  std::string id;       // stable: hash of the canonical config (independent of label and order)
  std::string label;    // "Fixed tau=0.1", or "lstm=off" for leave-one-out, "width=64,lr=1e-3"
  std::map<std::string, std::string> factors;  // factor -> level label (empty for variants)
  TrialConfig config;   // resolved and validated
  nlohmann::json canonical;  // canonical JSON of config (defaults filled in, sorted keys)
};

struct Trial {
  std::string id;       // stable: hash of (cell canonical config, seed)
  const Cell* cell = nullptr;
  std::uint64_t seed = 0;
};

struct StudySpec {
  std::string name;           // `study:`
  std::string title;
  std::string manifest_path;
  std::string manifest_text;  // the main file's text (includes are resolved into `cells`)
  std::string manifest_hash;  // hash of the resolved study (cells, seeds, eval)
  std::vector<Cell> cells;    // design order
  std::vector<std::uint64_t> seeds;
  EvalSpec eval;
  double wall_s = 0;          // per-trial wall limit from base budget.wall_s (0: none)
  nlohmann::json metrics;     // manifest `metrics:` as JSON
  nlohmann::json report;      // manifest `report:` as JSON
  std::map<std::string, std::string> slurm;  // manifest `slurm:`: sbatch options (not hashed)
  std::vector<std::string> design_notes;     // design_notes() (study/design.hpp): estimability
  std::vector<std::string> design_warnings;  //   and accepted aliasing, printed by `erts explain`

  std::vector<Trial> trials() const;  // cells x seeds, cell-major, stable order
};

}  // namespace erts::study
