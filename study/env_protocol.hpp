// `erts env ENV_ID [--set key=value]...`: the JSON-lines env protocol of docs/architecture.md
// ("The env protocol"). One JSON object per input line, exactly one JSON line answered.
#pragma once
#include <iosfwd>
#include <string>
#include <vector>

#include "envs/registry.hpp"

namespace erts::cli {

// Returns the process exit code: 0 at EOF, 2 for an unknown env id or bad --set (message on
// stderr listing the known ids / expected keys).
int run_env_protocol(const envs::EnvRegistry& reg, const std::string& id,
                     const std::vector<std::string>& sets, std::istream& in, std::ostream& out);

// `erts list envs`: every id with its spaces summary and parameter schema.
void print_env_list(const envs::EnvRegistry& reg, std::ostream& out);

}  // namespace erts::cli
