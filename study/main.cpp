// build/erts: the command-line interface (docs/architecture.md, Commands and exit codes); the
// subcommands and their parsing are study/cli.cpp's (one translation unit with CLI11).
#include <csignal>

#include <Eigen/Core>

#include "study/cli_main.hpp"

int main(int argc, char** argv) {
  // Determinism contract: fixed GEMM blocking, whatever this CPU's caches are.
  Eigen::setCpuCacheSizes(32 * 1024, 512 * 1024, 8 * 1024 * 1024);
  // A write past the file-size limit (ulimit -f) fails with EFBIG, reported as a store that
  // cannot be written, instead of killing the process mid-transaction.
  std::signal(SIGXFSZ, SIG_IGN);
  return erts::cli::run(argc, argv, ERTS_VERSION);
}
