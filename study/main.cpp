// build/erts: the command-line interface (DESIGN.md "Commands (contract)").
#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <iostream>

#include "core/error.hpp"
#include "study/cli.hpp"

int main(int argc, char** argv) {
  // Determinism contract: fixed GEMM blocking, whatever this CPU's caches are.
  Eigen::setCpuCacheSizes(32 * 1024, 512 * 1024, 8 * 1024 * 1024);
  CLI::App app{"erts: ablation and reproducibility studies for exploration-temperature RL"};
  app.require_subcommand(1);
  erts::cli::add_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int rc = app.exit(e);
    return rc == 0 ? 0 : 2;  // bad flags are bad input: exit 2
  }
  try {
    return erts::cli::run_selected(app);
  } catch (const erts::BadInput& e) {
    std::cerr << "erts: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    // Not the user's input: a bug or the machine (disk full). Say so instead of aborting.
    std::cerr << "erts: error: " << e.what() << "\n";
    return 1;
  }
}
