// The command line of build/erts, parsed and run (study/cli.cpp): the exit code is 0 on success,
// 1 when a check or trials failed, 2 for bad input; a run interrupted by a signal ends by that
// signal once everything is closed. `version` is the release (CHANGELOG.md).
#pragma once

namespace erts::cli {

int run(int argc, char** argv, const char* version);

}  // namespace erts::cli
