// Trials that have not finished but have a checkpoint: a long trial (the walker's 20,000-episode
// run) stopped by a time limit, a kill or a logout. `erts report` shows their curves
// so far in a section of its own, apart from the finished trials' tables, so that "how far did
// it get" is answered from the disk alone. A trial's checkpoint directory
// (DIR/checkpoints/<trial id>/) holds latest.ckpt (the runner's log curves and env-step count,
// study/runner.cpp) and trial.json ({trial_id, cell_id, cell, factors, seed}, written with the
// first checkpoint). Read-only: nothing is resumed or written.
#pragma once
#include <iosfwd>
#include <set>
#include <string>
#include <vector>

#include "core/results.hpp"

namespace erts::study {

// Every trial of DIR with a readable latest.ckpt and no finished ("done") row in `stored`, in
// trial-id order. A checkpoint that cannot be read (corrupt, or of an older format) or has no
// trial.json is skipped with a warning on `warn`.
std::vector<UnfinishedTrial> load_unfinished(const std::string& dir, const StudyResults& stored,
                                             std::ostream& warn);
// The same, given the ids of the finished trials (`erts status`, which reads no curves).
std::vector<UnfinishedTrial> load_unfinished(const std::string& dir,
                                             const std::set<std::string>& done, std::ostream& warn);

}  // namespace erts::study
