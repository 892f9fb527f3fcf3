#include "study/cli.hpp"

#include <iostream>

#include "envs/registry.hpp"
#include "study/env_protocol.hpp"

namespace erts::cli {
namespace {
struct EnvArgs {
  std::string id;
  std::vector<std::string> sets;
} env_args;
std::string list_what = "components";
}  // namespace

void add_commands(CLI::App& app) {
  auto* env = app.add_subcommand("env", "Serve an environment over the JSON-lines env protocol");
  env->add_option("ENV_ID", env_args.id, "Gymnasium id, e.g. CartPole-v1")->required();
  env->add_option("--set", env_args.sets, "env parameter key=value (repeatable)");
  auto* list = app.add_subcommand("list", "List registered envs or components with their parameters");
  list->add_option("what", list_what, "components | envs")
      ->check(CLI::IsMember({"components", "envs"}));
}

int run_selected(CLI::App& app) {
  if (app.got_subcommand("env"))
    return run_env_protocol(envs::env_registry(), env_args.id, env_args.sets, std::cin, std::cout);
  if (app.got_subcommand("list")) {
    if (list_what == "envs") {
      print_env_list(envs::env_registry(), std::cout);
      return 0;
    }
    std::cerr << "erts list components: arrives with the study engine\n";
    return 2;
  }
  return 2;
}

}  // namespace erts::cli
