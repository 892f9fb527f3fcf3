// build/erts: the command-line interface (docs/architecture.md, Commands and exit codes).
#include <csignal>

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <iostream>

#include "core/error.hpp"
#include "study/build_info.hpp"
#include "study/cli.hpp"

int main(int argc, char** argv) {
  // Determinism contract: fixed GEMM blocking, whatever this CPU's caches are.
  Eigen::setCpuCacheSizes(32 * 1024, 512 * 1024, 8 * 1024 * 1024);
  // A write past the file-size limit (ulimit -f) fails with EFBIG, reported as a store that
  // cannot be written, instead of killing the process mid-transaction.
  std::signal(SIGXFSZ, SIG_IGN);
  CLI::App app{"erts: ablation and reproducibility studies for exploration-temperature RL"};
  // --version: the release (CHANGELOG.md) and the build's identity, as a run's provenance
  // records it: the hash of the code it was compiled from, its commit, uncommitted changes.
  app.set_version_flag("--version", std::string("erts ") + ERTS_VERSION + " (code " +
                                        erts::kBuildCodeTree + ", commit " + erts::kBuildGitCommit +
                                        (erts::kBuildGitDirty ? ", with uncommitted changes" : "") +
                                        ")");
  app.require_subcommand(1);
  erts::cli::add_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int rc = app.exit(e);
    return rc == 0 ? 0 : 2;  // bad flags are bad input: exit 2
  }
  int interrupted_by = 0;
  try {
    return erts::cli::run_selected(app);
  } catch (const erts::Interrupted& e) {
    std::cerr << "erts: " << e.what() << "\n";
    interrupted_by = e.signal;
  } catch (const erts::BadInput& e) {
    std::cerr << "erts: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    // Not the user's input: a bug or the machine (disk full). Say so instead of aborting.
    std::cerr << "erts: error: " << e.what() << "\n";
    return 1;
  }
  // Everything is closed (the store unwound): end by the signal that interrupted the run.
  std::signal(interrupted_by, SIG_DFL);
  std::raise(interrupted_by);
  return 128 + interrupted_by;
}
