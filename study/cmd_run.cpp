// `erts run MANIFEST [--out DIR] [--jobs N] [--set key.path=value]... [--seeds N]`: expand the
// study, run every trial not yet done in DIR on N forked workers (study/scheduler.hpp), store
// each as it finishes (study/store.hpp), then write the report. Exit 0; 1 when trials failed
// (named on stderr); 2 for bad input (nothing is written: the manifest and the report spec are
// checked before DIR is touched, and a locked or incompatible DIR is refused).
// `--backend slurm` submits the unfinished trials as an sbatch job array plus a merge job
// instead, and returns (study/slurm.hpp); --slurm, --trials-per-task and --dry-run need it.
#include <algorithm>
#include <iostream>
#include <memory>
#include <optional>

#include "core/error.hpp"
#include "reports/report.hpp"
#include "reports/spec.hpp"
#include "study/cli.hpp"
#include "study/manifest.hpp"
#include "study/scheduler.hpp"
#include "study/slurm.hpp"
#include "study/store.hpp"
#include "study/unfinished.hpp"
#include "study/suite.hpp"

namespace erts::cli {

namespace {
struct RunArgs {
  std::string manifest, out;
  int jobs = 0;
  std::vector<std::string> sets;
  int seeds = 0;
  double checkpoint_every = 60;
  std::string backend = "local";
  std::vector<std::string> slurm;
  int trials_per_task = 1;
  bool dry_run = false;
  std::string reuse;
  bool allow_dirty = false;
};

// Run one study into `out` and write its report; the exit code of `erts run` for it.
int run_one(const study::StudySpec& spec, const std::string& manifest, const std::string& out,
            const RunArgs& a, std::optional<int> n) {
  for (const auto& w : spec.design_warnings) std::cerr << "erts: warning: " << w << "\n";
  study::SchedulerOptions opts;
  opts.jobs = a.jobs > 0 ? a.jobs : study::default_jobs();
  opts.checkpoint_every_s = a.checkpoint_every;
  opts.argv = "erts run " + manifest + " --out " + out + " --jobs " + std::to_string(opts.jobs);
  for (const auto& s : a.sets) opts.argv += " --set " + s;
  if (n) opts.argv += " --seeds " + std::to_string(*n);
  opts.reuse_dir = a.reuse;
  opts.reuse_allow_dirty = a.allow_dirty;
  if (!a.reuse.empty()) opts.argv += " --reuse " + a.reuse;
  study::RunSummary sum = study::run_study(spec, out, study::default_registries(), opts);

  // The trials are stored whatever happens to the report: `erts report DIR` redoes it.
  bool report_ok = true;
  try {
    StudyResults r = study::load_results(out);
    r.unfinished = study::load_unfinished(out, r, std::cerr);
    write_report(r, out);
  } catch (const std::exception& e) {
    report_ok = false;
    std::cerr << "erts: the report failed (" << e.what() << "); the results are in " << out
              << "/results.sqlite, retry with `erts report " << out << "`\n";
  }
  if (report_ok)
    std::cerr << "erts: results in " << out << "/results.sqlite, report " << out << "/report.md\n";
  if (sum.failed.empty()) return report_ok ? 0 : 1;
  std::cerr << "erts: " << sum.failed.size() << " trial(s) failed:\n";
  for (const auto& f : sum.failed)
    std::cerr << "  " << f.cell << " seed " << f.seed << " (" << f.trial_id << "): " << f.error
              << "\n";
  return 1;
}
}  // namespace

Command add_run_command(CLI::App& app) {
  auto a = std::make_shared<RunArgs>();
  auto* sub = app.add_subcommand(
      "run", "Run a study's trials (resuming: finished trials in DIR are skipped), then write the report");
  sub->add_option("MANIFEST", a->manifest, "the study manifest (YAML)")->required();
  sub->add_option("--out", a->out, "output directory (default: out/<study name>)");
  sub->add_option("--jobs", a->jobs, "parallel worker processes (default: the machine's cores)")
      ->check(at_least_one());
  sub->add_option("--set", a->sets, "override a path of the base: key.path=value (repeatable)");
  auto* seeds = sub->add_option("--seeds", a->seeds, "use seeds 0..N-1 instead of the manifest's")
                    ->check(at_least_one());
  sub->add_option("--checkpoint-every", a->checkpoint_every,
                  "seconds between a long trial's checkpoints (ppo; DIR/checkpoints/<trial>/; "
                  "0: every iteration). A rerun resumes each unfinished trial from its latest "
                  "checkpoint, with the same digest as an unbroken run (default: 60)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--reuse", a->reuse,
                  "copy in, instead of running, the finished trials of another study directory "
                  "that are trials of this one (equal trial ids: the same resolved configuration "
                  "and seed), if that store was written by this same build with the same "
                  "evaluation protocol (e.g. a full factorial reusing its half fraction's trials)");
  sub->add_flag("--allow-dirty", a->allow_dirty,
                "--reuse: accept trials of a build from a checkout with uncommitted changes (its "
                "provenance cannot show that those changes leave trials alone)");
  sub->add_option("--backend", a->backend,
                  "local: run here on --jobs workers (default); slurm: submit an sbatch job array "
                  "and a merge job, and return (DIR must be on a filesystem the nodes share)")
      ->check(CLI::IsMember({"local", "slurm"}));
  auto* slurm_opt = sub->add_option("--slurm", a->slurm,
                  "an sbatch option for --backend slurm, key=value: partition=short, time=1:00:00, "
                  "mem=2G, account=lab (repeatable; over the manifest's slurm: block)");
  auto* tpt = sub->add_option("--trials-per-task", a->trials_per_task,
                  "--backend slurm: trials per array task, run one after another (default 1)")
      ->check(at_least_one());
  auto* dry = sub->add_flag("--dry-run", a->dry_run,
                "--backend slurm: write the sbatch scripts into DIR/slurm/<k>/ without submitting");
  return {sub, [a, seeds, slurm_opt, tpt, dry] {
            if (a->backend != "slurm")
              for (auto* o : {slurm_opt, tpt, dry})
                if (o->count() > 0)
                  throw BadInput(o->get_name() + " needs --backend slurm");
            std::optional<int> n;
            if (seeds->count() > 0) n = a->seeds;
            // A suite (manifests/paper.yaml) runs several studies into <out>/<study>; every
            // study is loaded and checked before anything runs or is written.
            auto suite = study::load_suite(a->manifest);
            std::vector<std::string> manifests =
                suite ? suite->studies : std::vector<std::string>{a->manifest};
            std::vector<study::StudySpec> specs;
            for (const auto& m : manifests) {
              specs.push_back(study::load_study(m, a->sets, n));
              if (auto bad = reports::validate_report_spec(specs.back().metrics, specs.back().report))
                throw BadInput(m + ": " + *bad);
            }
            if (!a->reuse.empty() && suite)
              throw BadInput("--reuse " + a->reuse + ": " + a->manifest +
                             " is a suite; --reuse copies into one study (run that study alone)");
            if (!a->reuse.empty() && a->backend == "slurm")
              throw BadInput("--reuse needs --backend local");
            // More workers than cores is allowed (and recorded as what ran), but said once.
            if (a->jobs > study::default_jobs())
              std::cerr << "erts: warning: --jobs " << a->jobs << " is more than this machine's "
                        << study::default_jobs() << " core(s); the trials will share them\n";
            const std::string root =
                a->out.empty() ? "out/" + (suite ? suite->name : specs[0].name) : a->out;
            if (a->backend == "slurm") {
              if (suite)
                throw BadInput(a->manifest + ": a suite; --backend slurm submits one study at a "
                               "time (submit each of its studies with its own --out)");
              for (const auto& w : specs[0].design_warnings) std::cerr << "erts: warning: " << w << "\n";
              if (a->jobs > 0)
                std::cerr << "erts: warning: --jobs does not reach the array tasks: each runs "
                             "$SLURM_CPUS_PER_TASK workers (--slurm cpus-per-task=N; default 1)\n";
              study::slurm::SubmitOptions so;
              so.manifest = a->manifest;
              so.sets = a->sets;
              so.seeds = n;
              so.checkpoint_every_s = a->checkpoint_every;
              so.options = a->slurm;
              so.trials_per_task = a->trials_per_task;
              so.dry_run = a->dry_run;
              return study::slurm::submit(specs[0], root, so, std::cout, std::cerr);
            }
            int rc = 0;
            std::vector<std::string> dirs;
            for (std::size_t i = 0; i < specs.size(); ++i) {
              const std::string out = suite ? root + "/" + specs[i].name : root;
              dirs.push_back(out);
              if (suite)
                std::cerr << "erts: study " << (i + 1) << "/" << specs.size() << ": "
                          << specs[i].name << " -> " << out << "\n";
              rc = std::max(rc, run_one(specs[i], manifests[i], out, *a, n));
            }
            if (suite) {
              study::write_suite_report(*suite, root, dirs);
              std::cerr << "erts: suite report " << root << "/report.md\n";
            }
            return rc;
          }};
}

}  // namespace erts::cli
