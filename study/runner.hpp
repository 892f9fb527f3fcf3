// One trial's runner: builds the env and agent of a design cell, implements the TrialContext the
// agent trains through (random streams, evaluation schedule, wall-time limit, budget), and turns
// the run into a TrialResult (curves, digest, wall time, env steps, status and reason).
//
// A trial is a pure function of (resolved config, seed, build) (docs/architecture.md, Determinism rules): the
// runner keeps no state between trials, and everything random comes from SeedSequence(seed).
#pragma once
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <optional>
#include <string>

#include "components/registry.hpp"
#include "core/budget.hpp"
#include "core/results.hpp"
#include "envs/registry.hpp"
#include "study/study_spec.hpp"

namespace erts::study {

// What a trial is built from. Tests pass local registries with test-only components; the CLI
// passes default_registries().
struct Registries {
  const ComponentRegistry* components = nullptr;
  const envs::EnvRegistry* envs = nullptr;
};

// The process-wide registries (inline so that code that never calls it, such as unit tests with
// local registries, does not link every env and component).
inline Registries default_registries() { return {&component_registry(), &envs::env_registry()}; }

struct RunTrialOptions {
  // Overrides the cell's budget.wall_s (verify re-runs finished trials without the limit).
  std::optional<double> wall_s;
  // Where the trial keeps its checkpoints (latest.ckpt, best.ckpt; "" = none) and how often
  // an agent that checkpoints (ppo) writes the latest one, in wall-clock seconds (0: at every
  // iteration). A trial that finds a latest checkpoint resumes from it; a finished trial's
  // latest checkpoint is removed (best.ckpt, the best policy, stays).
  std::string checkpoint_dir;
  double checkpoint_every_s = 60;
};

// Asked of a trial in a worker process by the pool (SIGUSR1: its parent was interrupted): an
// agent that checkpoints writes its latest checkpoint at its next iteration's end and the trial
// stops by throwing TrialStopped; any other trial stops at its next env step. Set only from a
// signal handler (request_trial_stop_on_sigusr1) or a test.
extern volatile std::sig_atomic_t g_trial_stop_requested;
// Installs the SIGUSR1 handler that sets g_trial_stop_requested (in each pool worker).
void request_trial_stop_on_sigusr1();

// Thrown out of run_trial (and only for that) when g_trial_stop_requested stopped the trial: it
// is neither done nor failed, and its latest checkpoint (if any) is kept for the rerun.
// checkpointed: the checkpoint the stop asked for was written (its runner/stop_requested entry
// is 1); false: the trial stopped at once (its agent keeps no checkpoints, or the request came
// before its first one since it started).
struct TrialStopped : std::runtime_error {
  explicit TrialStopped(bool checkpointed)
      : std::runtime_error(checkpointed ? "trial stopped on request, its final checkpoint written"
                                        : "trial stopped on request, no checkpoint written"),
        checkpointed(checkpointed) {}
  bool checkpointed;
};

// The checkpoint files of a trial's checkpoint directory (RunTrialOptions::checkpoint_dir):
// latest.ckpt, and previous.ckpt, the one it replaced (a resume falls back to it when latest.ckpt
// does not read back whole: its checksum).
std::string latest_checkpoint(const std::string& checkpoint_dir);
std::string previous_checkpoint(const std::string& checkpoint_dir);

// Makes latest.ckpt of `checkpoint_dir` one that reads back whole, or removes it: a damaged
// file (truncated, corrupted: CheckpointReader's checksum) is moved aside to NAME.corrupt and
// named on `warn`, and previous.ckpt, if whole, takes its place. `who` names the trial in the
// messages ("cell seed 0").
void usable_checkpoint(const std::string& checkpoint_dir, const std::string& who,
                              std::FILE* warn);

// Run one trial to completion. Never throws for a trial that fails (only TrialStopped): a thrown exception
// (TrialFailure or any other), a non-finite value in the log or the final parameters, or the
// wall-time limit give status "failed" with the reason in `error`. The digest is computed
// for failed trials too (over what was logged), so a deterministic failure verifies as well.
TrialResult run_trial(const Trial& trial, const EvalSpec& eval, const Registries& reg,
                      const RunTrialOptions& opts = {});

}  // namespace erts::study
