// Subcommands of build/erts. Each subcommand registers itself in add_commands and runs in
// run_selected; exit codes: 0 success, 1 a check or trials failed, 2 bad input.
#pragma once
#include <CLI/CLI.hpp>

namespace erts::cli {
void add_commands(CLI::App& app);
int run_selected(CLI::App& app);
}  // namespace erts::cli
