// The data model between the store and the reports: plain records, no behaviour.
// study/ writes and reads them (SQLite); reports/ only reads them and never trains.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/trial_log.hpp"

namespace erts {

struct TrialResult {
  std::string trial_id;   // stable: hash of (cell config, seed)
  std::string cell_id;    // stable id of the design cell (same for every seed)
  std::string cell;       // the cell's label as the report shows it ("Fixed tau=0.1")
  std::map<std::string, std::string> factors;  // factor name -> level label (factorial designs)
  std::uint64_t seed = 0;
  std::string status;     // "done" | "failed"
  std::string error;      // why it failed
  std::string digest;     // trial_digest() of the log and final parameters
  double wall_s = 0;
  std::int64_t env_steps = 0;
  nlohmann::json config;  // the resolved, canonical configuration
  TrialLog log;
  // The agent's final parameters, as the digest covers them (empty for a trial that failed
  // before it had an agent). params_stored is false for a trial loaded from a store written
  // before parameters were stored: its digest cannot be recomputed without re-running it.
  std::vector<double> params;
  bool params_stored = true;
};

// A trial that has not finished but left a checkpoint (study/unfinished.hpp reads them): its
// curves so far, shown by the report apart from the finished trials.
struct UnfinishedTrial {
  TrialResult trial;            // status "unfinished"; log, env_steps, wall_s: so far (wall_s 0
                                // from a checkpoint that does not carry it)
  std::string checkpoint_path;  // DIR/checkpoints/<id>/latest.ckpt
  std::string written_utc;      // the checkpoint file's modification time, ISO 8601 UTC
};

struct StudyResults {
  std::string study;          // manifest `study:` name
  std::string title;
  std::string manifest_path;
  std::string manifest_text;
  std::vector<std::string> cells;   // cell labels in design order
  nlohmann::json metrics;     // manifest `metrics:` (list of metric expressions as strings)
  nlohmann::json report;      // manifest `report:` (tables, plots, baseline, paper numbers)
  std::map<std::string, std::string> provenance;  // git commit, compiler, flags, versions
  std::vector<TrialResult> trials;
  std::vector<UnfinishedTrial> unfinished;  // not from the store: study::load_unfinished()
};

}  // namespace erts
