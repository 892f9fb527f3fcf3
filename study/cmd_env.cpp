// `erts env ENV_ID [--set key=value]...`: the env protocol (study/env_protocol.hpp).
#include <iostream>
#include <memory>

#include "envs/registry.hpp"
#include "study/cli.hpp"
#include "study/env_protocol.hpp"

namespace erts::cli {

Command add_env_command(CLI::App& app) {
  struct Args {
    std::string id;
    std::vector<std::string> sets;
  };
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand("env", "Serve an environment over the JSON-lines env protocol");
  sub->add_option("ENV_ID", a->id, "Gymnasium id, e.g. CartPole-v1")->required();
  sub->add_option("--set", a->sets, "env parameter key=value (repeatable)");
  return {sub, [a] {
            return run_env_protocol(envs::env_registry(), a->id, a->sets, std::cin, std::cout);
          }};
}

}  // namespace erts::cli
