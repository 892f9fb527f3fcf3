#include "study/cli.hpp"

namespace erts::cli {
namespace {
std::vector<Command>& commands() {
  static std::vector<Command> c;
  return c;
}
}  // namespace

void add_commands(CLI::App& app) {
  commands() = {
      add_env_command(app),
      add_list_command(app),
      add_explain_command(app),
      add_report_command(app),
      add_run_command(app),
      add_verify_command(app),
  };
}

int run_selected(CLI::App& /*app*/) {
  for (const auto& c : commands())
    if (c.sub->parsed()) return c.run();
  return 2;
}

}  // namespace erts::cli
