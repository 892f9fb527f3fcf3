#include "core/shell.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>

namespace erts {

int run_shell(const std::string& cmd) {
  const pid_t pid = ::fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);  // as system(): the shell could not be run
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  return status;
}

}  // namespace erts
