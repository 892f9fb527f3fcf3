#include "study/shared_lock.hpp"

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "core/error.hpp"
#include "core/files.hpp"

namespace erts::study {
namespace fs = std::filesystem;

namespace {

std::string hostname() {
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) != 0) return "?";
  return host;
}

std::string field(const std::string& line, const std::string& key) {
  std::istringstream s(line);
  for (std::string w; s >> w;)
    if (w.rfind(key + "=", 0) == 0) return w.substr(key.size() + 1);
  return {};
}

std::string own_job() {
  const char* j = std::getenv("SLURM_JOB_ID");
  return j ? j : "";
}

}  // namespace

std::string sh_quote(const std::string& s) {
  std::string r = "'";
  for (char c : s) {
    if (c == '\'')
      r += "'\\''";
    else
      r += c;
  }
  return r + "'";
}

CommandOut run_shell(const std::string& cmd, bool merge_stderr) {
  CommandOut o;
  std::fflush(nullptr);
  FILE* p = popen((cmd + (merge_stderr ? " 2>&1" : "")).c_str(), "r");
  if (!p) return o;
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) o.out.append(buf.data(), n);
  int st = pclose(p);
  o.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return o;
}

bool slurm_state_ended(const std::string& state) {
  static const char* ended[] = {"COMPLETED", "CANCELLED",   "FAILED",   "TIMEOUT",
                                "NODE_FAIL", "PREEMPTED",   "BOOT_FAIL", "DEADLINE",
                                "OUT_OF_MEMORY", "SPECIAL_EXIT", "REVOKED"};
  for (const char* e : ended)
    if (state.rfind(e, 0) == 0) return true;
  return false;
}

std::optional<bool> slurm_job_active(const std::string& job) {
  CommandOut o = run_shell("squeue -h -j " + sh_quote(job) + " -o %T", true);
  if (o.rc == 0) {
    std::istringstream s(o.out);
    for (std::string state; s >> state;)
      if (!slurm_state_ended(state)) return true;
    return false;
  }
  // A job that ended long enough ago is unknown to slurmctld.
  if (o.out.find("Invalid job id") != std::string::npos) return false;
  return std::nullopt;
}

std::string SharedLock::owner_line() {
  return "host=" + hostname() + " pid=" + std::to_string(::getpid()) + " job=" + own_job() +
         " since=" + now_utc();
}

std::optional<LockOwner> SharedLock::owner(const std::string& path) {
  std::error_code ec;
  if (!fs::is_directory(path, ec)) return std::nullopt;
  LockOwner o;
  std::ifstream f(fs::path(path) / "owner");
  std::getline(f, o.line);
  if (o.line.empty()) return o;  // being created (or its creator died before writing)
  o.host = field(o.line, "host");
  o.job = field(o.line, "job");
  o.since = field(o.line, "since");
  o.pid = std::strtol(field(o.line, "pid").c_str(), nullptr, 10);
  if (o.host == hostname() && o.pid > 0 && ::kill(static_cast<pid_t>(o.pid), 0) != 0 &&
      errno == ESRCH) {
    o.stale = true;
    o.why_stale = "its process " + std::to_string(o.pid) + " on " + o.host + " is gone";
  } else if (!o.job.empty() && o.job == own_job()) {
    o.stale = true;
    o.why_stale = "it is an earlier run of this Slurm job (" + o.job + ")";
  } else if (!o.job.empty()) {
    if (auto active = slurm_job_active(o.job); active && !*active) {
      o.stale = true;
      o.why_stale = "its Slurm job " + o.job + " has ended";
    }
  }
  return o;
}

SharedLock::SharedLock(std::string path, const std::string& what) : path_(std::move(path)) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  for (;;) {
    if (::mkdir(path_.c_str(), 0755) == 0) break;
    if (errno != EEXIST)
      throw BadInput(path_ + ": cannot create the lock directory: " + std::strerror(errno));
    auto o = owner(path_);
    if (!o) continue;  // released meanwhile
    if (o->line.empty()) {
      // The owner file is written right after mkdir: wait for it a little.
      if (std::chrono::steady_clock::now() < give_up) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        continue;
      }
      o->stale = true;
      o->why_stale = "it has no owner after 5 s";
    }
    if (!o->stale) {
      std::string p = path_;
      path_.clear();
      throw BadInput(what + " is locked by " + o->line + " (" + p +
                     "); wait for it to finish, or, if that process is surely gone, remove " + p);
    }
    const std::string aside = path_ + ".stale." + std::to_string(::getpid());
    if (::rename(path_.c_str(), aside.c_str()) == 0) {
      std::error_code ec;
      fs::remove_all(aside, ec);
      took_over_ = true;
    }
  }
  const std::string tmp = path_ + "/owner.tmp";
  {
    std::ofstream f(tmp);
    f << owner_line() << "\n";
  }
  std::rename(tmp.c_str(), (path_ + "/owner").c_str());
}

SharedLock::~SharedLock() {
  if (path_.empty()) return;
  std::error_code ec;
  fs::remove(fs::path(path_) / "owner", ec);
  fs::remove(fs::path(path_) / "owner.tmp", ec);
  ::rmdir(path_.c_str());
}

}  // namespace erts::study
