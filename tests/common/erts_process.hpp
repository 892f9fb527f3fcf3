// Tests that drive the real binary (build/erts, ERTS_BINARY) and read what it leaves on disk:
// one place for running it with captured output, fresh temporary directories, and the store
// queries several tests share.
//
//   auto o = erts_test::run_erts("run " + erts_test::q(manifest) + " --out " + erts_test::q(dir));
//   EXPECT_EQ(o.rc, 0) << o.err;
#pragma once
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <functional>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "study/store.hpp"

namespace erts_test {

namespace fs = std::filesystem;

struct ProcessOut {
  int rc = -1;  // exit code; -1 if the process did not exit normally (a signal)
  std::string out, err;
  std::vector<std::string> lines() const {  // stdout, line by line
    std::vector<std::string> v;
    std::istringstream s(out);
    for (std::string l; std::getline(s, l);) v.push_back(l);
    return v;
  }
};

inline std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Single-quoted for the shell.
inline std::string q(const std::string& s) { return "'" + s + "'"; }

// An empty path under the temp directory, unique to this test process: erts_<tag>_<pid>.
inline std::string fresh_dir(const std::string& tag) {
  fs::path p = fs::temp_directory_path() / ("erts_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p.string();
}

// Runs build/erts with `args` (shell words) and `input` on stdin, with `env` added to its
// environment; captures stdout and stderr.
inline ProcessOut run_erts(const std::string& args, const std::string& input = "",
                           const std::vector<std::pair<std::string, std::string>>& env = {}) {
  static int n = 0;
  const fs::path base = fs::temp_directory_path() /
                        ("erts_io_" + std::to_string(::getpid()) + "_" + std::to_string(n++));
  const std::string in = base.string() + ".in", out = base.string() + ".out",
                    err = base.string() + ".err";
  std::ofstream(in, std::ios::binary) << input;
  std::string prefix;
  for (const auto& [k, v] : env) prefix += k + "=" + q(v) + " ";
  const std::string cmd = (prefix.empty() ? "" : "env " + prefix) + q(ERTS_BINARY) + " " + args +
                          " <" + q(in) + " >" + q(out) + " 2>" + q(err);
  const int st = std::system(cmd.c_str());
  ProcessOut o;
  o.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  o.out = slurp(out);
  o.err = slurp(err);
  fs::remove(in);
  fs::remove(out);
  fs::remove(err);
  return o;
}

// Starts build/erts with `args` in a session of its own, stdout to /dev/null and stderr to
// `err_path`; returns its pid (which is the session's process group). This process becomes a
// child subreaper, so that the run's workers, orphaned when it dies, are reaped by
// end_session.
inline pid_t spawn_erts_session(const std::vector<std::string>& args,
                                const std::string& err_path = "/dev/null") {
  ::prctl(PR_SET_CHILD_SUBREAPER, 1);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setsid();
    std::freopen("/dev/null", "w", stdout);
    std::freopen(err_path.c_str(), "w", stderr);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(ERTS_BINARY));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(ERTS_BINARY, argv.data());
    ::_exit(127);
  }
  return pid;
}

// SIGKILLs the session `pid` (the run and its workers) and waits until every process of it is
// gone: the run (unless `exited`: already reaped, its status in `status`) and each worker,
// reparented to this subreaper. Nothing of the run is left to touch its folder afterwards.
inline void end_session(pid_t pid, bool exited, int& status) {
  ::kill(-pid, SIGKILL);
  if (!exited) {
    ::kill(pid, SIGKILL);
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
  }
  int st = 0;
  while (::waitpid(-pid, &st, 0) > 0 || errno == EINTR) {
  }
}

// Starts build/erts with `args` in a session of its own (stdout and stderr to /dev/null), polls
// ready() every 50 ms for up to timeout_s or until the run ends on its own, then SIGKILLs the
// whole session (the run and its workers) and reaps it. True when ready() held before the kill:
// e.g. "a checkpoint exists", which a fixed delay cannot promise on a slow (sanitizer) build.
inline bool run_erts_until(const std::vector<std::string>& args, const std::function<bool()>& ready,
                           double timeout_s) {
  const pid_t pid = spawn_erts_session(args);
  bool ok = false, exited = false;
  int st = 0;
  for (double waited = 0; waited < timeout_s && !ok && !exited; waited += 0.05) {
    ::usleep(50000);
    ok = ready();
    exited = !ok && ::waitpid(pid, &st, WNOHANG) == pid;  // it ended on its own first
  }
  end_session(pid, exited, st);
  return ok;
}

// Starts build/erts with `args` in a session of its own (stdout to /dev/null, stderr kept),
// polls ready() every 50 ms for up to timeout_s; once it holds, sends `sig` to the run (its
// parent process only, as `kill PID` does) and waits up to wait_s for it to end (then SIGKILLs
// the session). A terminal's Ctrl-C reaches the workers too, which ignore it.
struct Signalled {
  bool ready = false;  // ready() held and the signal was sent
  int status = 0;      // waitpid's status (WIFSIGNALED / WTERMSIG...)
  std::string err;     // the run's stderr
};
inline Signalled run_erts_signalled(const std::vector<std::string>& args,
                                    const std::function<bool()>& ready, int sig,
                                    double timeout_s, double wait_s) {
  static int n = 0;
  const fs::path err_path = fs::temp_directory_path() /
                            ("erts_sig_" + std::to_string(::getpid()) + "_" + std::to_string(n++));
  const pid_t pid = spawn_erts_session(args, err_path.string());
  Signalled s;
  bool exited = false;
  for (double waited = 0; waited < timeout_s && !s.ready && !exited; waited += 0.05) {
    ::usleep(50000);
    s.ready = ready();
    exited = !s.ready && ::waitpid(pid, &s.status, WNOHANG) == pid;
  }
  if (s.ready) {
    ::kill(pid, sig);
    for (double waited = 0; waited < wait_s && !exited; waited += 0.05) {
      ::usleep(50000);
      exited = ::waitpid(pid, &s.status, WNOHANG) == pid;
    }
  }
  end_session(pid, exited, s.status);
  s.err = slurp(err_path);
  fs::remove(err_path);
  return s;
}

// Runs one SQL statement on a store file (as a shard is opened: the unix-dotfile VFS); a test
// failure if it cannot be opened or the statement fails.
inline void sql(const fs::path& db_path, const std::string& statement) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READWRITE, "unix-dotfile"), SQLITE_OK);
  char* err = nullptr;
  EXPECT_EQ(sqlite3_exec(db, statement.c_str(), nullptr, nullptr, &err), SQLITE_OK) << (err ? err : "");
  sqlite3_free(err);
  sqlite3_close(db);
}

// "<cell> seed <n>" -> digest ("failed" for a failed trial), for every trial of a store.
inline std::map<std::string, std::string> digests(const std::string& dir) {
  std::map<std::string, std::string> d;
  for (const auto& t : erts::study::load_results(dir).trials)
    d[t.cell + " seed " + std::to_string(t.seed)] = t.status == "done" ? t.digest : "failed";
  return d;
}

// Rows in the store's trials table (0 if there is no store).
inline std::size_t stored_rows(const std::string& dir) {
  sqlite3* db = nullptr;
  std::size_t n = 0;
  if (sqlite3_open_v2((dir + "/results.sqlite").c_str(), &db, SQLITE_OPEN_READONLY, nullptr) ==
      SQLITE_OK) {
    sqlite3_stmt* s = nullptr;
    if (sqlite3_prepare_v2(db, "SELECT count(*) FROM trials", -1, &s, nullptr) == SQLITE_OK &&
        sqlite3_step(s) == SQLITE_ROW)
      n = static_cast<std::size_t>(sqlite3_column_int64(s, 0));
    sqlite3_finalize(s);
  }
  sqlite3_close(db);
  return n;
}

// Compares a study's digests with the goldens committed at `golden_path`, or (with
// ERTS_UPDATE_GOLDENS=1, as scripts/update-goldens sets it) writes them there and skips.
// Goldens change whenever a trial's numbers change on purpose; commit them with that change.
#define ERTS_EXPECT_GOLDEN_DIGESTS(digests, golden_path, manifest_name)                          \
  do {                                                                                           \
    const std::map<std::string, std::string>& d_ = (digests);                                    \
    const std::string g_ = (golden_path);                                                        \
    if (const char* u_ = std::getenv("ERTS_UPDATE_GOLDENS"); u_ && std::string(u_) == "1") {     \
      nlohmann::json j_ = {{"note", std::string("trial digests of manifests/") + (manifest_name) + \
                                        " (Release, Debian 12); regenerate with "                \
                                        "scripts/update-goldens"},                               \
                           {"trials", d_}};                                                      \
      std::ofstream(g_) << j_.dump(2) << "\n";                                                   \
      GTEST_SKIP() << "goldens written to " << g_;                                               \
    }                                                                                            \
    ASSERT_TRUE(std::filesystem::exists(g_)) << "no goldens: run scripts/update-goldens";        \
    const auto golden_ = nlohmann::json::parse(erts_test::slurp(g_))                             \
                             .at("trials")                                                       \
                             .get<std::map<std::string, std::string>>();                         \
    EXPECT_EQ(d_, golden_) << "the digests of manifests/" << (manifest_name)                     \
                           << " changed; if on purpose, run scripts/update-goldens and commit "  \
                           << g_;                                                                \
  } while (0)

}  // namespace erts_test
