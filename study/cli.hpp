// Subcommands of build/erts (docs/architecture.md, Commands and exit codes). Exit codes: 0 success, 1 a check
// or trials failed, 2 bad input (main turns a BadInput into exit 2 with its message on stderr).
//
// Adding a subcommand (e.g. `run`) touches one file of its own and two lines here:
//   1. study/cmd_run.cpp defines `Command add_run_command(CLI::App& app)`: it calls
//      app.add_subcommand("run", "one line of help"), adds its options into a struct it owns
//      (e.g. a std::shared_ptr captured by the returned `run` lambda), and returns {sub, run}.
//      `run` returns the exit code; throw erts::BadInput for bad input (no disk writes before
//      the input is validated: load_study first).
//   2. declare it below, and add one line to the list in cli.cpp's add_commands.
// CLI11 gives every subcommand --help; give each option a help text.
#pragma once
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "components/registry.hpp"
#include "study/cli_print.hpp"
#include "study/manifest.hpp"

namespace erts::cli {

struct Command {
  CLI::App* sub = nullptr;
  std::function<int()> run;
};

Command add_env_command(CLI::App& app);      // study/cmd_env.cpp
Command add_list_command(CLI::App& app);     // study/cmd_list.cpp
Command add_explain_command(CLI::App& app);  // study/cmd_explain.cpp
Command add_report_command(CLI::App& app);   // study/cmd_report.cpp
Command add_run_command(CLI::App& app);      // study/cmd_run.cpp
Command add_verify_command(CLI::App& app);   // study/cmd_verify.cpp
Command add_merge_command(CLI::App& app);       // study/cmd_slurm.cpp
Command add_status_command(CLI::App& app);      // study/cmd_slurm.cpp
Command add_slurm_task_command(CLI::App& app);  // study/cmd_slurm.cpp (hidden)

// A count option's check: an integer >= 1 ("must be at least 1", not CLI11's range text).
CLI::Validator at_least_one();

void add_commands(CLI::App& app);
int run_selected(CLI::App& app);

}  // namespace erts::cli
