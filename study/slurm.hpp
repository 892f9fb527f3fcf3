// The Slurm backend: a study runs as an sbatch job array on a cluster, through Slurm itself.
//
//   erts run MANIFEST --out DIR --backend slurm [--slurm key=value]... [--trials-per-task K]
//            [--dry-run]
//
// submit() works out the trials not finished yet (done in DIR/results.sqlite or any shard, and
// not assigned to an array task still queued or running: `squeue -r -j` on the job ids recorded
// in DIR), splits them into array tasks of K trials, writes submission k's files, submits the
// array and a merge job that depends on it (`--dependency=afterany`), prints the job ids and
// returns. Nothing waits for the cluster.
//
// DIR (on a filesystem every node shares):
//   slurm/submit.lock/          a SharedLock while a submission is being made
//   slurm/<k>/plan.json         submission k: manifest path, --set, --seeds, the working
//                               directory, the manifest hash, every trial id of the study, the
//                               trials of each array task, the array and merge job ids
//   slurm/<k>/array.sh          the sbatch job-array script (`--dry-run` stops here)
//   slurm/<k>/merge.sh          the merge job's script
//   slurm/<k>/array_job         the array's job id, as the first task that ran saw it (for a
//                               dry-run script submitted by hand)
//   slurm/<k>/logs/             the jobs' output
//   shards/<job>_<task>.sqlite  one array task's store: written by that task alone
//   checkpoints/<trial>/        as with the local backend (a resubmitted trial resumes)
//   results.sqlite, report.md   written by `erts merge DIR`
// Every store in DIR is a shared-filesystem store (study/store.hpp, StoreFile): no WAL.
#pragma once
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "study/study_spec.hpp"

namespace erts::study::slurm {

struct SubmitOptions {
  std::string manifest;  // as given on the command line (the tasks load it from the same cwd)
  std::vector<std::string> sets;
  std::optional<int> seeds;
  double checkpoint_every_s = 60;
  std::vector<std::string> options;  // --slurm key=value, over the manifest's `slurm:` block
  int trials_per_task = 1;
  bool dry_run = false;
};

// The sbatch options of a study: the manifest's `slurm:` block with --slurm key=value on top.
// BadInput for a malformed option or one erts sets itself (array, output, chdir, ...).
std::map<std::string, std::string> sbatch_options(const StudySpec& spec,
                                                  const std::vector<std::string>& options);

// `erts run --backend slurm`. Exit 0 when submitted (or nothing left to submit), 1 when sbatch
// failed; BadInput (exit 2) for bad options, a DIR of another study or manifest, or a DIR a
// local run wrote.
int submit(const StudySpec& spec, const std::string& dir, const SubmitOptions& opts,
           std::ostream& out, std::ostream& err);

// One array task (`erts slurm-task DIR --submission k --task i`, what array.sh runs): its
// trials of submission k that are not done in another store, into its own shard.
int run_task(const std::string& dir, int submission, int task, std::ostream& err);

// `erts merge DIR`: folds DIR/shards/*.sqlite into DIR/results.sqlite (idempotent), then writes
// the report. Exit 1, writing nothing, when two stores hold a trial with different digests
// (both named), or when the shards come from different manifests or builds; 1 too when trials
// failed (as erts run).
int merge(const std::string& dir, std::ostream& out, std::ostream& err);

// `erts status DIR`: trials done / running / queued / failed / not started, from the stores and
// squeue (sacct where accounting is on).
int status(const std::string& dir, std::ostream& out, std::ostream& err);

}  // namespace erts::study::slurm
