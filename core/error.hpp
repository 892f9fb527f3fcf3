// Error types shared by every layer. BadInput means the user's input is wrong (exit code 2);
// its message already starts with where the problem is ("file:line:col: " or "--set key: ").
#pragma once
#include <stdexcept>
#include <string>

namespace erts {

struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A trial that cannot go on (NaN/Inf in loss, parameters or tau; wall-time limit exceeded).
// The study records the trial as failed with this message and goes on.
struct TrialFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A study run stopped by SIGINT or SIGTERM: everything finished is stored. main prints the
// message and ends by the same signal (so a shell sees the interruption).
struct Interrupted : std::runtime_error {
  int signal = 0;
  Interrupted(int sig, const std::string& what) : std::runtime_error(what), signal(sig) {}
};

}  // namespace erts
