// Runs a shell command and waits for it, as std::system does, but without std::system's
// blocking of SIGINT and SIGQUIT in the caller (POSIX has system() ignore them until the command
// ends). A stop signal sent to erts itself while a command runs (`erts run` drawing its plots
// with gnuplot) then acts at once instead of being swallowed: a signalled run ends by its signal
// at any moment (docs/reliability.md).
#pragma once
#include <string>

namespace erts {

// `/bin/sh -c cmd`; returns the wait status as std::system does (0: exited 0), or -1 when the
// shell could not be started.
int run_shell(const std::string& cmd);

}  // namespace erts
