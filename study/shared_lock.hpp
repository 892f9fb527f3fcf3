// A lock for a folder on a filesystem that several machines share (a Slurm cluster's NFS or
// Lustre): a directory made with mkdir(2), which is atomic on every such filesystem, not flock
// or fcntl (Lustre lacks both unless mounted with -o flock; NFS's go through a lock daemon).
//
//   <path>/          exists while the lock is held
//   <path>/owner     one line: "host=H pid=P job=J since=2026-12-21T10:00:00Z" (job: the
//                    holder's SLURM_JOB_ID, empty outside Slurm), written before it is renamed
//                    into place, so a reader sees all of it or nothing
//
// A lock is stale, and taken over, when its owner is known to be gone: on this host, the pid
// no longer exists; with a Slurm job, `squeue` no longer lists that job (or it is our own job:
// a requeued task's earlier incarnation). A live owner on another host outside Slurm cannot be
// checked from here: the lock is refused with the owner line and the path to remove by hand.
// Taking over renames the stale directory away first (rename is atomic too), so that of two
// processes taking over at once one wins.
#pragma once
#include <optional>
#include <string>

namespace erts::study {

struct LockOwner {
  std::string host, job, since, line;
  long pid = 0;
  bool stale = false;
  std::string why_stale;
};

class SharedLock {
 public:
  // Takes the lock at `path` (a directory to be created); `what` names the thing locked in the
  // BadInput thrown when a live owner holds it.
  SharedLock(std::string path, const std::string& what);
  ~SharedLock();
  SharedLock(const SharedLock&) = delete;
  SharedLock& operator=(const SharedLock&) = delete;

  // In a forked child: never release the parent's lock.
  void forget() { path_.clear(); }
  // True when the lock was taken over from a stale owner (its process died mid-write).
  bool took_over() const { return took_over_; }
  const std::string& path() const { return path_; }

  // The owner of the lock at `path`, nullopt when it is not held.
  static std::optional<LockOwner> owner(const std::string& path);
  // This process's owner line.
  static std::string owner_line();

 private:
  std::string path_;
  bool took_over_ = false;
};

// A job state of a job that has ended (COMPLETED, CANCELLED, FAILED, TIMEOUT, NODE_FAIL, ...):
// squeue may list such a job for a while (MinJobAge); it runs nothing any more.
bool slurm_state_ended(const std::string& state);

// Whether Slurm job `job` is still pending or running: true / false, nullopt when squeue
// cannot tell (not installed, controller down).
std::optional<bool> slurm_job_active(const std::string& job);

// Runs a shell command; its stdout (stderr too with merge_stderr) and exit status.
struct CommandOut {
  int rc = -1;
  std::string out;
};
CommandOut run_shell(const std::string& cmd, bool merge_stderr = false);

// Single-quoted for sh.
std::string sh_quote(const std::string& s);

}  // namespace erts::study
