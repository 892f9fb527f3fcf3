#include "study/cli.hpp"

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <iostream>

#include "core/error.hpp"
#include "study/build_info.hpp"
#include "study/cli_main.hpp"

namespace erts::cli {
namespace {
std::vector<Command>& commands() {
  static std::vector<Command> c;
  return c;
}
}  // namespace

CLI::Validator at_least_one() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        char* end = nullptr;
        errno = 0;
        long long n = std::strtoll(v.c_str(), &end, 10);
        if (v.empty() || *end != '\0' || errno == ERANGE) return "expected a whole number, got '" + v + "'";
        if (n < 1) return "must be at least 1, got " + v;
        return {};
      },
      "N >= 1");
}

void add_commands(CLI::App& app) {
  commands() = {
      add_env_command(app),
      add_list_command(app),
      add_explain_command(app),
      add_report_command(app),
      add_run_command(app),
      add_verify_command(app),
      add_merge_command(app),
      add_status_command(app),
      add_slurm_task_command(app),
  };
}

int run_selected(CLI::App& /*app*/) {
  for (const auto& c : commands())
    if (c.sub->parsed()) return c.run();
  return 2;
}

int run(int argc, char** argv, const char* version) {
  CLI::App app{"erts: ablation and reproducibility studies for exploration-temperature RL"};
  // --version: the release (CHANGELOG.md) and the build's identity, as a run's provenance
  // records it: the hash of the code it was compiled from, its commit, uncommitted changes.
  app.set_version_flag("--version", std::string("erts ") + version + " (code " +
                                        erts::kBuildCodeTree + ", commit " + erts::kBuildGitCommit +
                                        (erts::kBuildGitDirty ? ", with uncommitted changes" : "") +
                                        ")");
  app.require_subcommand(1);
  add_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int rc = app.exit(e);
    return rc == 0 ? 0 : 2;  // bad flags are bad input: exit 2
  }
  int interrupted_by = 0;
  try {
    return run_selected(app);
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

}  // namespace erts::cli
