// Fault injection for the fault soak (scripts/fault-soak, tests/soak/fault_soak_test.cpp): a
// named point in a write path where the process can be made to die as a machine, an OOM killer
// or a scheduler's time limit would kill it. Unset (every normal run), a point costs one load
// of a flag.
//
//   ERTS_FAULT=checkpoint-write:2   the 2nd checkpoint a process writes dies half written
//   ERTS_FAULT=store-commit:3       the 3rd trial the store commits dies inside its transaction
//   ERTS_FAULT=pool-done-sigint:1   `erts run` sends itself SIGINT just after its last trial
//                                   finished (a Ctrl-C at that moment), and goes on
//
// At the chosen call, fault_point SIGKILLs its whole process group (an `erts run` and its
// workers: a soak starts each run in a session of its own), so that nothing after it runs: no
// destructor, no rename, no COMMIT. Calls are counted per process (a worker counts its own).
#pragma once

namespace erts {

// The points: "checkpoint-write" (components/nn/checkpoint.cpp, between the two halves of the
// .tmp file) and "store-commit" (study/store.cpp, after a trial's rows, before COMMIT) die;
// "pool-done-sigint" (study/scheduler.cpp, as run_pool returns) signals this process only.
void fault_point(const char* name);

}  // namespace erts
