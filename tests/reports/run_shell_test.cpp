// run_shell (core/shell.hpp), which the plots run gnuplot with: it waits for the command as
// std::system does, but a SIGINT sent to the caller while the command runs acts at once (by
// default it ends the caller), where std::system would ignore it until the command ended.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "core/shell.hpp"

namespace {
namespace fs = std::filesystem;

TEST(RunShell, ReturnsTheCommandsWaitStatus) {
  EXPECT_EQ(erts::run_shell("true"), 0);
  const int st = erts::run_shell("exit 3");
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 3);
}

TEST(RunShell, ASigintToTheCallerWhileTheCommandRunsEndsTheCaller) {
  const fs::path marker =
      fs::temp_directory_path() / ("erts_run_shell_" + std::to_string(::getpid()));
  fs::remove(marker);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::signal(SIGINT, SIG_DFL);
    // The command's shell writes its pid, then becomes the sleep (exec), off the test's output.
    erts::run_shell("echo $$ > '" + marker.string() + ".tmp' && mv '" + marker.string() +
                    ".tmp' '" + marker.string() + "' && exec sleep 60 > /dev/null 2>&1");
    ::_exit(0);  // reached only if the SIGINT was held off until the command ended
  }
  // The command is running once its marker exists: then signal the caller alone.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!fs::exists(marker) && std::chrono::steady_clock::now() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_TRUE(fs::exists(marker));
  ::kill(pid, SIGINT);
  int st = 0;
  ::waitpid(pid, &st, 0);
  EXPECT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == SIGINT) << "status " << st;
  std::ifstream in(marker);
  pid_t command = 0;
  in >> command;
  if (command > 0) ::kill(command, SIGKILL);  // the orphaned command
  fs::remove(marker);
}

}  // namespace
