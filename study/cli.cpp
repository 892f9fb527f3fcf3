#include "study/cli.hpp"

#include <cerrno>
#include <cstdlib>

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

}  // namespace erts::cli
