// The local scheduler: runs a study's trials on N forked worker processes and stores each as it
// finishes; and verify, which re-runs stored trials and compares their digests.
//
// Why processes, not threads: each trial runs in a fresh fork() of the same parent, so nothing
// one trial does (a global, a crash, a runaway loop) can reach another, and results cannot
// depend on --jobs or on the order trials are scheduled in. Only the parent touches SQLite.
// A worker sends its TrialResult back as CBOR over a pipe (exact doubles, NaN included). A
// worker that dies (a signal, a non-zero exit) becomes a failed trial naming the cause; one
// that outlives its budget.wall_s (the in-process limit did not fire, e.g. an agent that never
// calls on_env_steps) is SIGKILLed after 1.25 * wall_s + 2 s. Workers die with the parent
// (PR_SET_PDEATHSIG), so killing `erts run` never leaves trials running.
#pragma once
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/results.hpp"
#include "study/runner.hpp"
#include "study/study_spec.hpp"

namespace erts::study {

// --jobs default: the machine's hardware threads (at least 1).
int default_jobs();

// One unit of work for the pool.
struct PoolJob {
  std::function<TrialResult()> run;                        // in the worker process
  std::function<TrialResult(const std::string&)> failed;  // in the parent, if the worker dies
  double kill_after_s = 0;                                 // 0: never
};

// Runs `jobs` on `workers` forked processes; `on_result(i, result)` is called in the parent as
// each finishes (completion order), `on_tick(running)` a few times a second, and `in_child()`
// first thing in every worker (to drop the parent's resources).
// A SIGINT/SIGTERM caught by run_study's handler throws Interrupted, the workers killed; with
// `on_stopping`, the first one instead asks every running worker to checkpoint and stop
// (SIGUSR1: study/runner.hpp, g_trial_stop_requested), calls on_stopping(running, grace_s),
// starts nothing new, stores what still finishes, and throws Interrupted once they are all
// gone, or at a second signal, or after grace_s seconds (the rest killed).
// Then on_stopped(job, outcome) tells, per trial in flight, how it ended.
enum class StopOutcome {
  checkpointed,  // it wrote the final checkpoint the stop asked for
  stopped,       // it stopped at once, writing none (no checkpoints, or none yet since it started)
  killed,        // a second signal, the grace period or a crash ended it first
};
void run_pool(const std::vector<PoolJob>& jobs, int workers,
              const std::function<void(std::size_t, TrialResult)>& on_result,
              const std::function<void(std::size_t)>& on_tick,
              const std::function<void()>& in_child,
              const std::function<void(std::size_t, double)>& on_stopping = {},
              const std::function<void(std::size_t, StopOutcome)>& on_stopped = {});

// The worker -> parent encoding of a result (CBOR of the record, curves included).
std::vector<std::uint8_t> encode_result(const TrialResult& r);
TrialResult decode_result(const std::vector<std::uint8_t>& bytes);  // throws on bad input

struct SchedulerOptions {
  int jobs = 0;                  // 0: default_jobs()
  std::ostream* progress = nullptr;  // nullptr: std::cerr
  std::optional<bool> terminal;  // progress bar; default: stderr is a terminal
  std::string argv;              // recorded in the store's runs table
  // Trials that checkpoint (ppo) write out_dir/checkpoints/<trial id>/latest.ckpt this often
  // (wall-clock seconds; 0: every iteration) and resume from it when rerun.
  double checkpoint_every_s = 60;
  // A Slurm array task (study/slurm.hpp): the store to write instead of out_dir/results.sqlite
  // (its own shard, opened as a shared-filesystem store), and the only trials to run
  // (nullptr: all). Checkpoints stay in out_dir/checkpoints/.
  std::string store_db;
  const std::set<std::string>* only = nullptr;
  // Another study's directory whose finished trials with this study's trial ids are copied in
  // instead of run (a trial id is a hash of the resolved configuration and seed, and a trial a
  // pure function of them and the build): e.g. walker_factorial.yaml's 2^6 cells include every
  // cell of walker_half_fraction.yaml's 2^(6-1). Refused (BadInput) when that store was written
  // by another build (or one whose commit is unknown, or, without reuse_allow_dirty, a build from
  // a checkout with uncommitted changes), with another evaluation protocol, or fails its digest
  // check.
  std::string reuse_dir;
  bool reuse_allow_dirty = false;  // reuse trials of a build from a checkout with uncommitted changes
};

// The result stored for a trial whose worker died or could not run it: status failed, `why`.
TrialResult failed_result(const Trial& t, const std::string& why);

// Re-runs finished trials to compare their digests (`erts verify`, `erts verify --against`):
// in a pool of `jobs` workers (0: default_jobs()), without the wall-time limit (a finished
// trial is re-run however loaded the machine is), each result to on_result(index, result).
void rerun_trials(const std::vector<Trial>& trials, const EvalSpec& eval, const Registries& reg,
                  int jobs, const std::function<void(std::size_t, TrialResult)>& on_result);

struct FailedTrial {
  std::string trial_id, cell, error;
  std::uint64_t seed = 0;
};

struct RunSummary {
  std::size_t total = 0;    // trials in the study
  std::size_t skipped = 0;  // already done in the store
  std::size_t ran = 0;
  std::size_t reused = 0;   // copied from SchedulerOptions::reuse_dir
  std::vector<FailedTrial> failed;  // in design order
};

// `erts run` without the report: opens (and locks) the store in `out_dir`, checks the manifest
// against it, runs every trial not done yet, stores each as it finishes. BadInput for a locked
// directory or an incompatible manifest (nothing is run).
RunSummary run_study(const StudySpec& spec, const std::string& out_dir, const Registries& reg,
                     const SchedulerOptions& opts = {});

// A trial config rebuilt from its stored canonical JSON ({role: {type|id: name, key: "text"}},
// as study/manifest_validate.cpp writes it):
// what verify re-runs, so that verify needs the store alone.
TrialConfig config_from_canonical(const nlohmann::json& canonical);

struct VerifySummary {
  std::size_t stored = 0;     // trials in the store
  std::size_t checked = 0;
  std::size_t skipped_failed = 0;  // failed trials are not re-run
  std::size_t unchecked = 0;  // trials without stored parameters (older store): not recomputed
  std::size_t differing = 0;  // trials with a mismatch (= mismatches.size())
  // One line per such trial, in design order: "cell seed S (trial id): stored X, now Y" for a
  // re-run that differs, and/or "stored digest X, but its stored curves and parameters give Z
  // (the store was edited or corrupted)".
  std::vector<std::string> mismatches;
};

// `erts verify`: recomputes every stored digest from the stored curves and parameters, then
// re-runs `k` stored trials (0: all; otherwise k spread evenly over the design order), each
// from its own stored configuration, with the stored evaluation protocol and no wall-time
// limit, and compares digests.
VerifySummary verify_study(const std::string& dir, std::size_t k, const Registries& reg,
                           int jobs, std::ostream& out);

}  // namespace erts::study
