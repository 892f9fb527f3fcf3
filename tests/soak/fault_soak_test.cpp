// The fault soak: a mixed study (dqn, grpo, ppo with an MLP, ppo with the LSTM and prioritized
// replay, ppo with per-state ERTS and its world model and uncertainty net) driven through a
// seeded schedule of interruptions, resumed after each: SIGKILLs of the whole run and SIGINTs
// at random moments, and kills inside a checkpoint write and inside a store commit
// (ERTS_FAULT, core/fault.hpp). Now and then a trial's latest checkpoint is truncated or
// corrupted by hand: the resume must detect it (its checksum), name the file, and fall back to
// the previous checkpoint or the trial's start. Whenever the study completes, every digest must
// equal the unbroken run's and the store must hold each trial exactly once; a trial once stored
// as done must never change. A completed study starts over in a new folder until the planned
// interruptions are spent.
//
// `make test` runs the short version (8 interruptions); scripts/fault-soak the long one
// (ERTS_SOAK_INTERRUPTIONS, ERTS_SOAK_SEED, ERTS_SOAK_SCALE: budgets x SCALE). The schedule is
// a function of the seed; where an interruption lands in a trial depends on the machine's
// speed, which is the point: no moment may change a result.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "tests/common/erts_process.hpp"

namespace {
namespace fs = std::filesystem;

long env_or(const char* name, long fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::strtol(v, nullptr, 10) : fallback;
}

// Each trial a second or two at scale 1 on the project's 2-core machine: long enough that
// interruptions land inside trials, short enough that the ones without checkpoints (dqn,
// grpo: they restart) finish between them.
std::string manifest_text(long scale) {
  const auto n = [&](long v) { return std::to_string(v * scale); };
  return R"(study: fault-soak
base:
  env: {id: CartPole-v1}
  agent: {type: ppo, num_envs: 2, num_steps: 64, num_minibatches: 2, update_epochs: 2}
  budget: {env_steps: )" + n(1000000) + R"(}
design:
  type: variants
  variants:
    "dqn":
      {agent: {type: dqn, lr: 1e-3, gamma: 0.99, batch: 32, target_update: 500,
               learning_starts: 500, train_freq: 1},
       torso: {type: mlp, width: 32, depth: 2}, replay: {type: uniform, capacity: 5000},
       temperature: {type: erts, kappa: 1.0, tau_min: 0.1, tau_max: 2.0}, budget.env_steps: )" +
         n(250000) + R"(}
    "grpo":
      {agent: {type: grpo, group_size: 8, minibatch: 256},
       torso: {type: mlp, width: 32, depth: 2, activation: tanh},
       temperature: {type: fixed, tau: 1.0}, budget: {iterations: )" + n(2000) + R"(}}
    "ppo mlp walker":
      {env: {id: BipedalWalker-v3}, normalize: {type: running}, budget.env_steps: )" + n(61440) + R"(,
       agent.num_steps: 256}
    "ppo lstm prioritized":
      {torso: {type: lstm, hidden: 32}, replay: {type: prioritized}, agent.replay_rollouts: 2,
       entropy: {type: tau_coupled}, temperature: {type: erts, signal: td_error, window: 5}}
    "ppo per-state erts":
      {env: {id: Pendulum-v1}, normalize: {type: running}, budget.env_steps: )" + n(500000) + R"(,
       temperature: {type: erts_per_state, kappa: 0.5, tau_min: 0.5, tau_max: 1.5},
       world_model: {type: dynamics, width: 16}, uncertainty: {type: state_uncertainty_net, width: 16}}
seeds: 1
eval: {every: 40960, episodes: 1, policy: behaviour}
metrics: [peak(eval_return)]
)";
}

enum Kind { kSigkill, kSigint, kCheckpointWrite, kStoreCommit };
const char* kKindName[] = {"SIGKILL", "SIGINT", "during a checkpoint write", "during a store commit"};

struct Counts {
  int interruptions = 0, by_kind[4] = {0, 0, 0, 0}, runs = 0, resumes = 0, corrupted = 0,
      detected = 0, reported = 0, studies = 0, compared = 0, mismatches = 0;
};

// Every trial of a store, "cell seed n" -> digest ("failed" for a failed one); empty if none.
std::map<std::string, std::string> stored(const std::string& dir) {
  std::error_code ec;
  if (!fs::exists(dir + "/results.sqlite", ec)) return {};
  return erts_test::digests(dir);
}

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + what.size())) ++n;
  return n;
}

class Soak {
 public:
  Soak(fs::path root, std::uint64_t seed, long scale)
      : root_(std::move(root)), rng_(seed), manifest_(root_ / "m.yaml") {
    fs::create_directories(root_);
    std::ofstream(manifest_) << manifest_text(scale);
  }

  // The reference: the same study, never interrupted.
  void run_unbroken() {
    const auto r = erts_test::run_erts("run " + erts_test::q(manifest_.string()) + " --out " +
                                       erts_test::q((root_ / "unbroken").string()) + " --jobs 2");
    ASSERT_EQ(r.rc, 0) << r.err;
    unbroken_ = stored((root_ / "unbroken").string());
    ASSERT_EQ(unbroken_.size(), 5u);
    for (const auto& [trial, digest] : unbroken_) ASSERT_NE(digest, "failed") << trial;
  }

  void run(int planned) {
    // The first four interruptions are one of each kind (in a seeded order), the rest drawn.
    std::vector<Kind> first = {kSigkill, kSigint, kCheckpointWrite, kStoreCommit};
    std::shuffle(first.begin(), first.end(), rng_);
    int round = 0;
    while (c_.interruptions < planned && round < 6 * planned + 20) {
      const Kind kind = c_.interruptions < 4 ? first[static_cast<std::size_t>(c_.interruptions)]
                                             : static_cast<Kind>(rng_() % 4);
      one_round(kind, round++);
      if (::testing::Test::HasFatalFailure()) return;
    }
    EXPECT_EQ(c_.interruptions, planned) << "the study kept finishing before its interruptions";
    finish_study();  // the last one, uninterrupted to its end
  }

  const Counts& counts() const { return c_; }

 private:
  std::string out() const { return (root_ / ("study" + std::to_string(c_.studies))).string(); }

  std::vector<std::string> args() const {
    // Checkpoints every 0.2 s: many of them, so that kills land before, during and after one.
    return {"run", manifest_.string(), "--out", out(), "--jobs", "2", "--checkpoint-every", "0.2"};
  }

  // Starts the run (with ERTS_FAULT for the fault kinds), interrupts it as `kind` says, and
  // waits until every process of it is gone. Returns whether it was interrupted (it may end
  // first: the study finished, or the fault point was not reached) and its stderr.
  std::pair<bool, std::string> interrupt(Kind kind) {
    const fs::path err = root_ / "run.err";
    std::uniform_real_distribution<double> when(0.05, 3.0);
    const double delay = when(rng_);
    std::uniform_int_distribution<int> nth(1, 4);
    const int k = nth(rng_);
    if (kind == kCheckpointWrite) ::setenv("ERTS_FAULT", ("checkpoint-write:" + std::to_string(k)).c_str(), 1);
    if (kind == kStoreCommit) ::setenv("ERTS_FAULT", ("store-commit:" + std::to_string(k)).c_str(), 1);
    const pid_t pid = erts_test::spawn_erts_session(args(), err.string());
    ::unsetenv("ERTS_FAULT");
    ++c_.runs;
    int status = 0;
    bool exited = false;
    const auto wait_for = [&](double seconds) {
      for (double waited = 0; waited < seconds && !exited; waited += 0.01) {
        exited = ::waitpid(pid, &status, WNOHANG) == pid;
        if (!exited) ::usleep(10000);
      }
    };
    bool interrupted = false;
    if (kind == kSigkill || kind == kSigint) {
      wait_for(delay);  // a random moment (the run may end first)
      if (!exited) {
        interrupted = true;
        ::kill(kind == kSigkill ? -pid : pid, kind == kSigkill ? SIGKILL : SIGINT);
        wait_for(300);
        EXPECT_TRUE(exited) << "the run did not end after " << kKindName[kind];
        if (exited && kind == kSigint) {
          EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGINT) << status;
        }
      }
    } else {
      wait_for(600);
      EXPECT_TRUE(exited) << "the run did not end";
      interrupted = exited && WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
      if (exited && !interrupted) {
        EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
      }
    }
    erts_test::end_session(pid, exited, status);
    std::string text = erts_test::slurp(err);
    fs::remove(err);
    return {interrupted, text};
  }

  void one_round(Kind kind, int round) {
    const auto [interrupted, err] = interrupt(kind);
    c_.resumes += static_cast<int>(count_of(err, " resumes from its checkpoint at "));
    for (auto it = pending_.begin(); it != pending_.end();) {
      std::error_code ec;
      if (err.find(*it) != std::string::npos && err.find("kept as " + *it + ".corrupt") != std::string::npos)
        ++c_.reported;
      if (fs::exists(*it + ".corrupt", ec)) {
        ++c_.detected;
        it = pending_.erase(it);
      } else {
        ++it;
      }
    }
    EXPECT_EQ(err.find("erts worker:"), std::string::npos) << err;
    if (interrupted) {
      ++c_.interruptions;
      ++c_.by_kind[kind];
    }
    check_store(err);
    if (!interrupted) {
      // It ran to its end: the study is complete.
      EXPECT_NE(err.find("erts: results in "), std::string::npos) << err;
      compare_and_start_over();
      return;
    }
    if (round % 5 == 2) corrupt_one(round);
  }

  // What the store holds now: every trial at most once, a done trial never changed since.
  void check_store(const std::string& err) {
    const auto now = stored(out());
    for (const auto& [trial, digest] : now) {
      EXPECT_EQ(unbroken_.count(trial), 1u) << trial;
      if (digest == "failed") ADD_FAILURE() << trial << " stored as failed\n" << err;
      const auto seen = done_.find(trial);
      if (seen != done_.end()) {
        EXPECT_EQ(seen->second, digest) << trial << " changed";
      }
      done_[trial] = digest;
    }
    for (const auto& [trial, digest] : done_)
      EXPECT_EQ(now.count(trial), 1u) << "a finished trial was lost: " << trial;
  }

  // Truncates or corrupts one unfinished trial's latest checkpoint (alternately).
  void corrupt_one(int round) {
    std::vector<fs::path> latest;
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(out() + "/checkpoints", ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
      if (it->path().filename() == "latest.ckpt") latest.push_back(it->path());
    if (latest.empty()) return;
    std::sort(latest.begin(), latest.end());
    const fs::path p = latest[rng_() % latest.size()];
    const auto size = fs::file_size(p);
    if (round % 2 == 0) {
      fs::resize_file(p, size / 2);
    } else {
      std::fstream f(p, std::ios::in | std::ios::out | std::ios::binary);
      f.seekp(static_cast<std::streamoff>(size / 2));
      char b = 0;
      f.read(&b, 1);
      f.seekp(static_cast<std::streamoff>(size / 2));
      b = static_cast<char>(b ^ 0x5a);
      f.write(&b, 1);
    }
    ++c_.corrupted;
    pending_.push_back(p.string());
  }

  void compare_and_start_over() {
    const auto got = stored(out());
    EXPECT_EQ(got.size(), unbroken_.size());
    for (const auto& [trial, digest] : unbroken_) {
      ++c_.compared;
      const auto it = got.find(trial);
      if (it == got.end() || it->second != digest) {
        ++c_.mismatches;
        ADD_FAILURE() << trial << ": unbroken " << digest << ", interrupted "
                      << (it == got.end() ? "missing" : it->second);
      }
    }
    EXPECT_TRUE(pending_.empty()) << "a corrupted checkpoint was never detected: " << pending_[0];
    pending_.clear();
    done_.clear();
    ++c_.studies;
  }

  void finish_study() {
    const auto r = erts_test::run_erts("run " + erts_test::q(manifest_.string()) + " --out " +
                                       erts_test::q(out()) + " --jobs 2 --checkpoint-every 0.2");
    ASSERT_EQ(r.rc, 0) << r.err;
    c_.resumes += static_cast<int>(count_of(r.err, " resumes from its checkpoint at "));
    ++c_.runs;
    for (const auto& p : pending_)
      if (fs::exists(p + ".corrupt")) ++c_.detected;
    pending_.erase(std::remove_if(pending_.begin(), pending_.end(),
                                  [](const std::string& p) { return fs::exists(p + ".corrupt"); }),
                   pending_.end());
    check_store(r.err);
    compare_and_start_over();
  }

  fs::path root_;
  std::mt19937_64 rng_;
  fs::path manifest_;
  std::map<std::string, std::string> unbroken_, done_;
  std::vector<std::string> pending_;  // corrupted checkpoints not yet detected
  Counts c_;
};

TEST(FaultSoak, EveryInterruptionResumesToTheUnbrokenDigests) {
  const int planned = static_cast<int>(env_or("ERTS_SOAK_INTERRUPTIONS", 8));
  const auto seed = static_cast<std::uint64_t>(env_or("ERTS_SOAK_SEED", 1));
  const long scale = env_or("ERTS_SOAK_SCALE", 1);
  const fs::path root = erts_test::fresh_dir("fault_soak");
  Soak soak(root, seed, scale);
  soak.run_unbroken();
  ASSERT_FALSE(::testing::Test::HasFailure());
  soak.run(planned);
  const Counts& c = soak.counts();
  std::cout << "fault soak (seed " << seed << ", scale " << scale << "): " << c.interruptions
            << " interruptions (";
  for (int k = 0; k < 4; ++k) std::cout << (k ? ", " : "") << c.by_kind[k] << " " << kKindName[k];
  std::cout << ") over " << c.runs << " runs; " << c.resumes << " resumes from a checkpoint; "
            << c.corrupted << " checkpoints corrupted by hand, " << c.detected << " detected ("
            << c.reported << " reported by name in the run's output); " << c.studies
            << " studies completed, " << c.compared << " digests compared, " << c.mismatches
            << " mismatches\n";
  for (int k = 0; k < 4 && planned >= 4; ++k) EXPECT_GT(c.by_kind[k], 0) << kKindName[k];
  EXPECT_EQ(c.mismatches, 0);
  EXPECT_EQ(c.detected, c.corrupted);
  EXPECT_GT(c.resumes, 0);
  if (!::testing::Test::HasFailure()) fs::remove_all(root);
}

}  // namespace
