// The Slurm backend's commands (study/slurm.hpp): `erts merge DIR`, `erts status DIR`, and the
// hidden `erts slurm-task DIR --submission K --task I` that an array task's script runs.
// Exit codes as everywhere: 0 success; 1 a check failed (a digest conflict, a mix of manifests
// or builds) or trials failed; 2 bad input.
#include <iostream>
#include <memory>

#include "study/cli.hpp"
#include "study/slurm.hpp"

namespace erts::cli {

Command add_merge_command(CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  auto* sub = app.add_subcommand(
      "merge", "Fold a Slurm study's shards (DIR/shards/*.sqlite) into DIR/results.sqlite and write the report");
  sub->add_option("DIR", *dir, "the study folder `erts run --backend slurm` submitted into")->required();
  return {sub, [dir] { return study::slurm::merge(*dir, std::cout, std::cerr); }};
}

Command add_status_command(CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  auto* sub = app.add_subcommand(
      "status", "Trials done, running, queued, failed and not started of a study folder (a Slurm study's "
      "stores and squeue, or a local run's store)");
  sub->add_option("DIR", *dir, "the study folder")->required();
  return {sub, [dir] { return study::slurm::status(*dir, std::cout, std::cerr); }};
}

Command add_slurm_task_command(CLI::App& app) {
  struct Args {
    std::string dir;
    int submission = 0, task = -1;
  };
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand("slurm-task", "(internal) one array task of a Slurm submission");
  sub->group("");  // hidden from --help: array.sh runs it
  sub->add_option("DIR", a->dir, "the study folder")->required();
  sub->add_option("--submission", a->submission, "submission number (DIR/slurm/<k>/)")->required();
  sub->add_option("--task", a->task, "array task index ($SLURM_ARRAY_TASK_ID)")->required();
  return {sub, [a] { return study::slurm::run_task(a->dir, a->submission, a->task, std::cerr); }};
}

}  // namespace erts::cli
