#include "study/scheduler.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <map>
#include <stdexcept>
#include <thread>

#include "components/nn/checkpoint.hpp"
#include "core/error.hpp"
#include "core/fault.hpp"
#include "core/params.hpp"
#include "study/manifest.hpp"
#include "study/progress.hpp"
#include "study/store.hpp"

namespace erts::study {
namespace {

using Clock = std::chrono::steady_clock;

// SIGINT / SIGTERM during `erts run`: the handler only records the signal; the pool sees it
// within its 100 ms poll and stops (workers killed, everything finished already stored).
// A first signal lets the trials in flight write a checkpoint (run_pool's on_stopping); a second
// one, or kStopGraceS, ends them at once.
volatile std::sig_atomic_t g_stop_signal = 0;
volatile std::sig_atomic_t g_stop_count = 0;
extern "C" void on_stop_signal(int sig) {
  g_stop_signal = sig;
  g_stop_count = g_stop_count + 1;
}
constexpr double kStopGraceS = 30;  // Slurm's default KillWait between SIGTERM and SIGKILL
// A worker's exit status when it stopped on request (TrialStopped): with its final checkpoint
// written, or at once without one.
constexpr int kExitCheckpointed = 6;
constexpr int kExitStopped = 7;

// Installs on_stop_signal for SIGINT and SIGTERM for its lifetime (run_study only: verify and
// tests keep the default actions).
struct StopSignals {
  struct sigaction old_int{}, old_term{};
  StopSignals() {
    g_stop_signal = 0;
    g_stop_count = 0;
    struct sigaction sa{};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0;  // no SA_RESTART: poll() returns at once
    ::sigaction(SIGINT, &sa, &old_int);
    ::sigaction(SIGTERM, &sa, &old_term);
  }
  ~StopSignals() { restore(); }
  // The previous actions again (from here a signal acts at once: by default it ends the process).
  void restore() {
    if (restored) return;
    restored = true;
    ::sigaction(SIGINT, &old_int, nullptr);
    ::sigaction(SIGTERM, &old_term, nullptr);
  }
  bool restored = false;
};

bool write_all(int fd, const std::uint8_t* p, std::size_t n) {
  while (n > 0) {
    ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

struct Running {
  std::size_t job;
  pid_t pid;
  int fd;
  Clock::time_point started;
  std::vector<std::uint8_t> bytes;
  std::string killed;  // why the parent killed it
};

std::string describe_exit(int status) {
  if (WIFSIGNALED(status)) {
    int sig = WTERMSIG(status);
    const char* name = strsignal(sig);
    return "worker died: signal " + std::to_string(sig) + " (" + (name ? name : "?") + ")";
  }
  if (WIFEXITED(status)) return "worker exited with status " + std::to_string(WEXITSTATUS(status));
  return "worker ended abnormally";
}

// Kills and reaps every worker still running when the pool unwinds (an exception in
// on_result, e.g. a full disk): no orphaned trials.
struct Reaper {
  std::vector<Running>& running;
  ~Reaper() {
    for (auto& r : running) {
      ::kill(r.pid, SIGKILL);
      ::close(r.fd);
      int st = 0;
      ::waitpid(r.pid, &st, 0);
    }
  }
};

}  // namespace

int default_jobs() {
  unsigned n = std::thread::hardware_concurrency();
  return n ? static_cast<int>(n) : 1;
}

std::vector<std::uint8_t> encode_result(const TrialResult& r) {
  nlohmann::json curves = nlohmann::json::object();
  for (const auto& [name, s] : r.log.curves()) curves[name] = {{"x", s.x}, {"y", s.y}};
  nlohmann::json j = {{"trial_id", r.trial_id}, {"cell_id", r.cell_id},   {"cell", r.cell},
                      {"factors", r.factors},   {"seed", r.seed},         {"status", r.status},
                      {"error", r.error},       {"digest", r.digest},     {"wall_s", r.wall_s},
                      {"env_steps", r.env_steps}, {"config", r.config},   {"curves", curves}};
  // The parameters as their raw bytes (CBOR would spend a type byte per number).
  std::vector<std::uint8_t> pb(r.params.size() * sizeof(double));
  if (!pb.empty()) std::memcpy(pb.data(), r.params.data(), pb.size());
  j["params"] = nlohmann::json::binary(std::move(pb));
  return nlohmann::json::to_cbor(j);
}

TrialResult decode_result(const std::vector<std::uint8_t>& bytes) {
  nlohmann::json j = nlohmann::json::from_cbor(bytes);
  TrialResult r;
  r.trial_id = j.at("trial_id").get<std::string>();
  r.cell_id = j.at("cell_id").get<std::string>();
  r.cell = j.at("cell").get<std::string>();
  r.factors = j.at("factors").get<std::map<std::string, std::string>>();
  r.seed = j.at("seed").get<std::uint64_t>();
  r.status = j.at("status").get<std::string>();
  r.error = j.at("error").get<std::string>();
  r.digest = j.at("digest").get<std::string>();
  r.wall_s = j.at("wall_s").get<double>();
  r.env_steps = j.at("env_steps").get<std::int64_t>();
  r.config = j.at("config");
  for (const auto& [name, c] : j.at("curves").items()) {
    Series& s = r.log.series(name);
    s.x = c.at("x").get<std::vector<double>>();
    s.y = c.at("y").get<std::vector<double>>();
  }
  const auto& pb = j.at("params").get_binary();
  r.params.resize(pb.size() / sizeof(double));
  if (!r.params.empty()) std::memcpy(r.params.data(), pb.data(), r.params.size() * sizeof(double));
  return r;
}

void run_pool(const std::vector<PoolJob>& jobs, int workers,
              const std::function<void(std::size_t, TrialResult)>& on_result,
              const std::function<void(std::size_t)>& on_tick,
              const std::function<void()>& in_child,
              const std::function<void(std::size_t, double)>& on_stopping,
              const std::function<void(std::size_t, StopOutcome)>& on_stopped) {
  const std::size_t n_workers = static_cast<std::size_t>(std::max(1, workers));
  const pid_t parent = ::getpid();
  std::vector<Running> running;
  Reaper reaper{running};
  std::size_t next = 0;

  auto spawn = [&](std::size_t i) {
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0)
      throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
    std::fflush(nullptr);  // nothing buffered may be written twice
    // SIGUSR1 (the stop request) is held from before the fork until the worker has installed
    // its handler: sent earlier, its default action would kill the worker before its checkpoint.
    sigset_t usr1, before;
    sigemptyset(&usr1);
    sigaddset(&usr1, SIGUSR1);
    ::sigprocmask(SIG_BLOCK, &usr1, &before);
    pid_t pid = ::fork();
    if (pid != 0) ::sigprocmask(SIG_SETMASK, &before, nullptr);
    if (pid < 0) {
      ::close(fds[0]);
      ::close(fds[1]);
      throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
    }
    if (pid == 0) {
      // A worker leaves SIGINT / SIGTERM to its parent (a terminal's Ctrl-C reaches the whole
      // process group): the parent stops the pool and kills its workers.
      ::signal(SIGINT, SIG_IGN);
      ::signal(SIGTERM, SIG_IGN);
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent) ::_exit(3);  // the parent died before prctl
      request_trial_stop_on_sigusr1();  // the parent's on_stopping: checkpoint and stop
      ::sigprocmask(SIG_SETMASK, &before, nullptr);  // a request sent meanwhile arrives now
      ::close(fds[0]);
      int rc = 0;
      try {
        if (in_child) in_child();
        TrialResult r = jobs[i].run();
        auto bytes = encode_result(r);
        if (!write_all(fds[1], bytes.data(), bytes.size())) rc = 4;
      } catch (const TrialStopped& e) {
        rc = e.checkpointed ? kExitCheckpointed : kExitStopped;  // no result
      } catch (const std::exception& e) {
        std::fprintf(stderr, "erts worker: %s\n", e.what());
        rc = 5;
      } catch (...) {
        rc = 5;
      }
      ::close(fds[1]);
      std::fflush(nullptr);
      ::_exit(rc);  // no atexit handlers, no destructors of the parent's objects
    }
    ::close(fds[1]);
    running.push_back({i, pid, fds[0], Clock::now(), {}, {}});
  };

  // A finished worker's result, decoded; handed to on_result only after the free slots have
  // been refilled, so that storing it (an SQLite commit) does not hold up the next trial.
  std::vector<std::pair<std::size_t, TrialResult>> finished;
  // Stopping (a first SIGINT/SIGTERM, with on_stopping): no new trial starts, the running ones
  // were asked to checkpoint and stop; one that finishes meanwhile is still stored, one that
  // stops (or dies) leaves no result, so that a rerun resumes it.
  bool stopping = false;
  Clock::time_point stop_deadline{};
  std::sig_atomic_t stop_count_seen = 0;
  auto finish = [&](std::size_t k) {
    Running r = std::move(running[k]);
    running.erase(running.begin() + static_cast<std::ptrdiff_t>(k));
    ::close(r.fd);
    int status = 0;
    while (::waitpid(r.pid, &status, 0) < 0 && errno == EINTR) {
    }
    TrialResult result;
    bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0 && r.killed.empty();
    if (ok) {
      try {
        result = decode_result(r.bytes);
      } catch (const std::exception& e) {
        ok = false;
        r.killed = std::string("worker sent an unreadable result: ") + e.what();
      }
    }
    if (!ok && stopping) {
      const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      if (on_stopped)
        on_stopped(r.job, code == kExitCheckpointed ? StopOutcome::checkpointed
                          : code == kExitStopped    ? StopOutcome::stopped
                                                    : StopOutcome::killed);
      return;
    }
    if (!ok) result = jobs[r.job].failed(r.killed.empty() ? describe_exit(status) : r.killed);
    finished.emplace_back(r.job, std::move(result));
  };

  while (next < jobs.size() || !running.empty()) {
    if (g_stop_signal && !stopping) {
      if (!on_stopping || running.empty()) throw Interrupted(g_stop_signal, "interrupted");
      stopping = true;
      stop_count_seen = g_stop_count;
      stop_deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                         std::chrono::duration<double>(kStopGraceS));
      for (const auto& r : running) ::kill(r.pid, SIGUSR1);
      on_stopping(running.size(), kStopGraceS);
    }
    if (stopping && (running.empty() || g_stop_count != stop_count_seen ||
                     Clock::now() > stop_deadline)) {
      if (on_stopped)  // the Reaper kills them as the exception unwinds
        for (const auto& r : running) on_stopped(r.job, StopOutcome::killed);
      throw Interrupted(g_stop_signal, "interrupted");
    }
    while (!stopping && running.size() < n_workers && next < jobs.size()) spawn(next++);
    std::vector<pollfd> pfds;
    for (const auto& r : running) pfds.push_back({r.fd, POLLIN, 0});
    int rc = ::poll(pfds.data(), pfds.size(), 100);
    if (rc < 0 && errno != EINTR) throw std::runtime_error(std::string("poll: ") + std::strerror(errno));
    // Walk backwards so that finishing (erasing) one keeps the others' indices valid.
    for (std::size_t k = running.size(); k-- > 0;) {
      if (rc > 0 && (pfds[k].revents & (POLLIN | POLLHUP | POLLERR))) {
        std::uint8_t buf[65536];
        ssize_t got = ::read(running[k].fd, buf, sizeof buf);
        if (got > 0) {
          running[k].bytes.insert(running[k].bytes.end(), buf, buf + got);
        } else if (got == 0 || errno != EINTR) {
          finish(k);
          continue;
        }
      }
      const PoolJob& job = jobs[running[k].job];
      if (job.kill_after_s > 0 && running[k].killed.empty()) {
        double s = std::chrono::duration<double>(Clock::now() - running[k].started).count();
        if (s > job.kill_after_s) {
          ::kill(running[k].pid, SIGKILL);
          running[k].killed = "wall-time limit exceeded: worker killed after " +
                              format_double(std::round(s * 100) / 100) + " s";
        }
      }
    }
    if (!finished.empty()) {
      while (!stopping && running.size() < n_workers && next < jobs.size()) spawn(next++);
      for (auto& [job, result] : finished) on_result(job, std::move(result));
      finished.clear();
    }
    if (on_tick) on_tick(running.size());
  }
  if (stopping) throw Interrupted(g_stop_signal, "interrupted");  // the last ones finished
}

void rerun_trials(const std::vector<Trial>& trials, const EvalSpec& eval, const Registries& reg,
                  int jobs, const std::function<void(std::size_t, TrialResult)>& on_result) {
  std::vector<PoolJob> pool;
  RunTrialOptions no_limit;
  no_limit.wall_s = 0;
  for (const auto& t : trials)
    pool.push_back({[&t, &eval, &reg, no_limit] { return run_trial(t, eval, reg, no_limit); },
                    [&t](const std::string& why) { return failed_result(t, why); }, 0.0});
  run_pool(pool, jobs > 0 ? jobs : default_jobs(), on_result, nullptr, nullptr);
}

TrialResult failed_result(const Trial& t, const std::string& why) {
  TrialResult r;
  r.trial_id = t.id;
  r.cell_id = t.cell->id;
  r.cell = t.cell->label;
  r.factors = t.cell->factors;
  r.seed = t.seed;
  r.config = t.cell->canonical;
  r.status = "failed";
  r.error = why;
  r.digest = trial_digest(r.log, {});
  return r;
}

namespace {

// What a trial stopped by a signal left for the rerun, as `erts run` reports it: the outcome,
// and the checkpoint on disk (its env steps and whether the stop asked for it).
std::string stop_outcome_words(StopOutcome o, const std::string& checkpoint_dir) {
  std::int64_t steps = -1, final = 0;
  try {
    const nn::CheckpointReader r(latest_checkpoint(checkpoint_dir));
    steps = r.read_int("runner/env_steps");
    if (r.has("runner/stop_requested")) final = r.read_int("runner/stop_requested");
  } catch (const std::exception&) {  // none, or not whole: the rerun says which
  }
  const std::string from = steps < 0 ? "the rerun starts it from the beginning"
                                     : "the rerun resumes from its checkpoint at " +
                                           std::to_string(steps) + " env steps";
  switch (o) {
    case StopOutcome::checkpointed:
      if (steps >= 0 && final == 1)
        return "final checkpoint written at " + std::to_string(steps) + " env steps (" + from + ")";
      return "said it wrote its final checkpoint, but none is on disk; " + from;
    case StopOutcome::stopped:
      return "stopped before writing a checkpoint; " + from;
    case StopOutcome::killed:
      break;
  }
  return "killed before its final checkpoint; " + from;
}

double kill_after(const Cell& c, std::optional<double> override_wall) {
  double wall = override_wall ? *override_wall : parse_budget(c.config).wall_s;
  return wall > 0 ? 1.25 * wall + 2.0 : 0.0;
}

}  // namespace

namespace {

// SchedulerOptions::reuse_dir: copies the finished trials of `from` whose ids are pending here
// into `store` (relabelled with this study's cells), removes them from `pending`, and returns
// how many. Nothing is copied unless every check passes.
// The checks come first (reusable_trials), before the study's own store is opened, so that a
// refused --reuse leaves nothing on disk.
StudyResults reusable_trials(const StudySpec& spec, const std::string& from, bool allow_dirty,
                             std::ostream& err) {
  const Store src(from, Store::Mode::read);
  const EvalSpec e = src.eval();
  if (e.every != spec.eval.every || e.episodes != spec.eval.episodes || e.greedy != spec.eval.greedy)
    throw BadInput("--reuse " + from + ": its evaluation protocol differs from this study's; its "
                   "trials' curves would not be this study's");
  const nlohmann::json mine = build_provenance(nlohmann::json(collect_provenance()).dump());
  for (const RunRow& r : src.runs()) {
    const nlohmann::json theirs = build_provenance(r.provenance);
    const nlohmann::json raw = nlohmann::json::parse(r.provenance.empty() ? "{}" : r.provenance);
    if (raw.value("git_commit", "unknown") == "unknown")
      throw BadInput("--reuse " + from + ": run " + std::to_string(r.run_id) +
                     " was computed by a build of unknown commit (not built in a git checkout): "
                     "equal provenance cannot show equal code, so its trials are not reused");
    if (theirs.value("git_dirty", "false") == "true") {
      if (!allow_dirty)
        throw BadInput("--reuse " + from + ": run " + std::to_string(r.run_id) +
                       " was built from a checkout with uncommitted changes, which its provenance "
                       "cannot tell apart; commit and rebuild, or pass --allow-dirty if the "
                       "changes cannot touch a trial");
      err << "erts: warning: --reuse " << from << ": run " << r.run_id
          << " was built from a checkout with uncommitted changes (--allow-dirty)\n";
    }
    if (theirs != mine)
      throw BadInput("--reuse " + from + ": its run " + std::to_string(r.run_id) +
                     " was computed by another build (" + theirs.dump() + "; this one: " +
                     mine.dump() + "); a trial is a function of its configuration, seed and "
                     "build, so its trials are not this build's: run them here instead");
  }
  StudyResults sr = src.load();
  const DigestCheck dc = check_stored_digests(sr);
  if (!dc.mismatches.empty())
    throw BadInput("--reuse " + from + ": " + std::to_string(dc.mismatches.size()) +
                   " stored trial(s) do not match their digests (e.g. " + dc.mismatches[0] + ")");
  return sr;
}

std::size_t reuse_trials(Store& store, const StudyResults& sr, const std::vector<Trial>& trials,
                         std::vector<std::size_t>& pending, const std::string& from,
                         std::int64_t run_id, std::ostream& err) {
  std::map<std::string, const TrialResult*> done;
  for (const TrialResult& t : sr.trials)
    if (t.status == "done" && t.params_stored) done[t.trial_id] = &t;
  std::vector<std::size_t> rest;
  std::size_t n = 0;
  for (std::size_t i : pending) {
    const Trial& t = trials[i];
    auto it = done.find(t.id);
    if (it == done.end()) {
      rest.push_back(i);
      continue;
    }
    TrialResult copy = *it->second;
    copy.cell = t.cell->label;
    copy.cell_id = t.cell->id;
    copy.factors = t.cell->factors;
    store.put_trial(copy, static_cast<std::int64_t>(i), run_id);
    ++n;
  }
  pending = std::move(rest);
  err << "erts: reused " << n << " finished trial(s) of " << from << " (same trial ids, same build, digests checked)\n";
  return n;
}

}  // namespace

RunSummary run_study(const StudySpec& spec, const std::string& out_dir, const Registries& reg,
                     const SchedulerOptions& opts) {
  std::ostream& err = opts.progress ? *opts.progress : std::cerr;
  const int workers = opts.jobs > 0 ? opts.jobs : default_jobs();
  StoreFile file;
  if (!opts.store_db.empty()) file = {opts.store_db, true};
  std::optional<StudyResults> reusable;
  if (!opts.reuse_dir.empty()) reusable = reusable_trials(spec, opts.reuse_dir, opts.reuse_allow_dirty, err);
  Store store(out_dir, Store::Mode::write, file);
  std::set<std::string> done = store.begin_study(spec);
  const std::vector<Trial> trials = spec.trials();

  RunSummary sum;
  std::vector<std::size_t> pending;  // indices into trials (design order)
  for (std::size_t i = 0; i < trials.size(); ++i) {
    if (opts.only && !opts.only->count(trials[i].id)) continue;
    ++sum.total;
    if (!done.count(trials[i].id)) pending.push_back(i);
  }
  sum.skipped = sum.total - pending.size();

  auto job_of = [&](const Trial& t) {
    const EvalSpec& eval = spec.eval;
    RunTrialOptions ro;
    ro.checkpoint_dir = out_dir + "/checkpoints/" + t.id;
    ro.checkpoint_every_s = opts.checkpoint_every_s;
    return PoolJob{[&t, &eval, &reg, ro] { return run_trial(t, eval, reg, ro); },
                   [&t](const std::string& why) { return failed_result(t, why); },
                   kill_after(*t.cell, std::nullopt)};
  };
  std::vector<PoolJob> jobs;
  for (std::size_t i : pending) jobs.push_back(job_of(trials[i]));

  const std::int64_t run_id = store.begin_run(workers, opts.argv);
  if (!opts.reuse_dir.empty()) {
    sum.reused = reuse_trials(store, *reusable, trials, pending, opts.reuse_dir, run_id, err);
    jobs.clear();
    for (std::size_t i : pending) jobs.push_back(job_of(trials[i]));
  }
  Progress progress(err, opts.terminal.value_or(::isatty(2) == 1), pending.size(), sum.skipped + sum.reused);
  std::vector<std::pair<std::size_t, FailedTrial>> failed;
  StopSignals stop_signals;
  // Ends the run interrupted by `signal`, saying what is stored and what a rerun does.
  const auto interrupted = [&](int signal, const std::string& what, const std::string& rerun) {
    progress.interrupted();
    throw Interrupted(signal, what + std::to_string(sum.skipped + sum.reused + sum.ran) + " of " +
                                  std::to_string(sum.total) + " trials stored; rerun the same command to " +
                                  rerun);
  };
  try {
  run_pool(
      jobs, workers,
      [&](std::size_t j, TrialResult r) {
        const std::size_t ord = pending[j];
        store.put_trial(r, static_cast<std::int64_t>(ord), run_id);
        ++sum.ran;
        if (r.status != "done") failed.push_back({ord, {r.trial_id, r.cell, r.error, r.seed}});
        progress.finished(r);
      },
      [&](std::size_t running) { progress.tick(running); },
      [&] { store.forget_in_child(); },
      [&](std::size_t running, double grace_s) {
        progress.interrupted();
        err << "erts: stopping: the " << running << " trial(s) in flight write a checkpoint at "
            << "their next iteration and stop (killed after " << grace_s
            << " s; signal again to stop at once)\n";
        err.flush();
      },
      [&](std::size_t j, StopOutcome o) {
        const Trial& t = trials[pending[j]];
        err << "erts:   " << t.cell->label << " seed " << t.seed << ": "
            << stop_outcome_words(o, out_dir + "/checkpoints/" + t.id) << "\n";
        err.flush();
      });
  } catch (const Interrupted& e) {
    interrupted(e.signal, "interrupted: ", "resume");
  }
  // A signal that came after the pool's last look (every trial had finished) is not lost: with
  // the handlers restored first, it either was recorded before (the run ends interrupted here,
  // everything stored) or arrives after and acts at once. Either way a run that is signalled
  // ends by that signal, whatever moment it came at.
  fault_point("pool-done-sigint");  // tests: a Ctrl-C just as the last trial finished
  stop_signals.restore();
  if (g_stop_signal) interrupted(g_stop_signal, "interrupted after every trial finished: ", "write the report");
  store.end_run(run_id);
  std::sort(failed.begin(), failed.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& f : failed) sum.failed.push_back(std::move(f.second));
  progress.close(sum.failed.size());
  return sum;
}

TrialConfig config_from_canonical(const nlohmann::json& canonical) {
  TrialConfig cfg;
  if (!canonical.is_object()) throw BadInput("stored config: not a JSON object");
  // Nested objects flatten to dotted keys; scalars become the text a manifest would hold.
  std::function<void(RawParams&, const std::string&, const nlohmann::json&)> add =
      [&](RawParams& out, const std::string& key, const nlohmann::json& v) {
        if (v.is_object()) {
          for (const auto& [k, sub] : v.items()) add(out, key + "." + k, sub);
          return;
        }
        std::string text;
        if (v.is_string())
          text = v.get<std::string>();
        else if (v.is_boolean())
          text = v.get<bool>() ? "true" : "false";
        else if (v.is_number_integer())
          text = v.dump();
        else if (v.is_number_float())
          text = format_double(v.get<double>());
        else
          text = v.dump();
        out[key] = {text, "stored config " + key};
      };
  for (const auto& [role, body] : canonical.items()) {
    ComponentConfig c;
    c.where = "stored config " + role;
    if (!body.is_object()) throw BadInput("stored config: role '" + role + "' is not an object");
    const std::string tk(type_key(role));  // `id` for env, `type` otherwise
    for (const auto& [k, v] : body.items()) {
      if (k == tk && role != "budget" && v.is_string())
        c.type = v.get<std::string>();
      else
        add(c.params, k, v);
    }
    cfg[role] = std::move(c);
  }
  return cfg;
}

VerifySummary verify_study(const std::string& dir, std::size_t k, const Registries& reg,
                           int jobs, std::ostream& out) {
  Store store(dir, Store::Mode::read);
  const EvalSpec eval = store.eval();
  StudyResults stored = store.load();
  VerifySummary sum;
  sum.stored = stored.trials.size();

  std::vector<std::size_t> done;  // indices into stored.trials (design order)
  for (std::size_t i = 0; i < stored.trials.size(); ++i) {
    if (stored.trials[i].status == "done")
      done.push_back(i);
    else
      ++sum.skipped_failed;
  }
  std::vector<std::size_t> pick;
  if (k == 0 || k >= done.size()) {
    pick = done;
  } else {
    for (std::size_t i = 0; i < k; ++i) pick.push_back(done[i * done.size() / k]);
  }

  // Per stored trial, what is wrong with it (empty: nothing).
  std::vector<std::string> wrong(stored.trials.size());
  auto what = [&](const TrialResult& s) {
    return s.cell + " seed " + std::to_string(s.seed) + " (" + s.trial_id + ")";
  };

  // First the store against itself: every digest recomputed from the stored curves and
  // parameters. An edited or corrupted curve shows only here: a re-run reproduces the
  // original numbers, hence the stored digest.
  for (std::size_t i = 0; i < stored.trials.size(); ++i) {
    const TrialResult& s = stored.trials[i];
    if (!s.params_stored) {
      ++sum.unchecked;
      continue;
    }
    const std::string from_store = trial_digest(s.log, s.params);
    if (from_store != s.digest)
      wrong[i] = "stored digest " + s.digest + ", but its stored curves and parameters give " +
                 from_store + " (the store was edited or corrupted)";
  }

  // Then each picked trial re-run from its own stored configuration (not its cell's first
  // trial's: one edited row must not make its siblings fail).
  std::vector<Cell> cells(pick.size());
  std::vector<Trial> trials;
  for (std::size_t j = 0; j < pick.size(); ++j) {
    const TrialResult& t = stored.trials[pick[j]];
    cells[j].id = t.cell_id;
    cells[j].label = t.cell;
    cells[j].factors = t.factors;
    cells[j].canonical = t.config;
    cells[j].config = config_from_canonical(t.config);
    trials.push_back({t.trial_id, &cells[j], t.seed});
  }
  rerun_trials(trials, eval, reg, jobs, [&](std::size_t j, TrialResult r) {
        const std::size_t i = pick[j];
        const TrialResult& s = stored.trials[i];
        ++sum.checked;
        std::string rerun;
        if (r.status != "done")
          rerun = "stored done " + s.digest + ", now failed: " + r.error;
        else if (r.digest != s.digest)
          rerun = "stored " + s.digest + ", now " + r.digest;
        if (!rerun.empty()) wrong[i] = wrong[i].empty() ? rerun : rerun + "; " + wrong[i];
        out << (wrong[i].empty() ? "ok      " + what(s) + " " + r.digest
                                 : "DIFFERS " + what(s) + ": " + wrong[i])
            << "\n";
        out.flush();
  });
  for (std::size_t i = 0; i < stored.trials.size(); ++i) {
    if (wrong[i].empty()) continue;
    ++sum.differing;
    sum.mismatches.push_back(what(stored.trials[i]) + ": " + wrong[i]);
  }
  return sum;
}

}  // namespace erts::study
