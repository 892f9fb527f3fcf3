// The SQLite store: exact round trip of results, resume (done skipped, failed re-run), the
// directory lock, and the manifest-change rule (supersets only).
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "core/error.hpp"
#include "study/scheduler.hpp"
#include "study/store.hpp"
#include "tests/common/erts_process.hpp"
#include "tests/study/runner_testkit.hpp"

using namespace erts;
namespace fs = std::filesystem;

namespace {

std::string fresh_dir(const std::string& name) { return erts_test::fresh_dir("store_" + name); }

study::RunSummary run(const study::StudySpec& spec, const std::string& dir, int jobs = 2) {
  return testkit::run_quietly(spec, dir, jobs);
}

study::StudySpec two_cells(int seeds) {
  return testkit::make_spec({testkit::make_cell("a", {}, {{"env_steps", "300"}}),
                             testkit::make_cell("b", {{"lr", "0.02"}}, {{"env_steps", "300"}})},
                            seeds);
}

}  // namespace

TEST(StoreResume, RoundTripIsExact) {
  auto dir = fresh_dir("roundtrip");
  TrialResult r;
  r.trial_id = "t1";
  r.cell_id = "c1";
  r.cell = "Fixed tau=0.1";
  r.factors = {{"kappa", "0.5"}};
  r.seed = 18446744073709551615ULL;  // uint64 max survives the int64 column
  r.status = "failed";
  r.error = "non-finite value in curve loss[1]";
  r.digest = "0123456789abcdef";
  r.wall_s = 1.25;
  r.env_steps = 1234;
  r.config = {{"agent", {{"type", "probe"}}}};
  r.log.series("loss").add(1, 0.1 + 0.2);
  r.log.series("loss").add(2, NAN);
  r.log.series("eval_return").add(500, -INFINITY);
  r.log.series("empty");
  {
    study::Store s(dir, study::Store::Mode::write);
    s.begin_study(testkit::make_spec({}, 1));
    s.put_trial(r, 0, s.begin_run(1, "test"));
  }
  StudyResults out = study::load_results(dir);
  ASSERT_EQ(out.trials.size(), 1u);
  const TrialResult& o = out.trials[0];
  EXPECT_EQ(o.trial_id, r.trial_id);
  EXPECT_EQ(o.cell, r.cell);
  EXPECT_EQ(o.factors, r.factors);
  EXPECT_EQ(o.seed, r.seed);
  EXPECT_EQ(o.status, r.status);
  EXPECT_EQ(o.error, r.error);
  EXPECT_EQ(o.digest, r.digest);
  EXPECT_EQ(o.wall_s, r.wall_s);
  EXPECT_EQ(o.env_steps, r.env_steps);
  EXPECT_EQ(o.config, r.config);
  ASSERT_EQ(o.log.curves().size(), 3u);
  EXPECT_EQ(o.log.find("loss")->y[0], 0.1 + 0.2);
  EXPECT_TRUE(std::isnan(o.log.find("loss")->y[1]));
  EXPECT_EQ(o.log.find("eval_return")->y[0], -INFINITY);
  EXPECT_TRUE(o.log.find("empty")->empty());
  EXPECT_EQ(trial_digest(o.log, {}), trial_digest(r.log, {}));
  EXPECT_EQ(out.study, "probe-study");
  EXPECT_EQ(out.manifest_text, "study: probe-study\n");
  EXPECT_FALSE(out.provenance.at("compiler").empty());
  EXPECT_FALSE(out.provenance.at("git_commit").empty());
  EXPECT_EQ(out.provenance.at("sqlite"), sqlite3_libversion());
}

TEST(StoreResume, ResumeSkipsDoneTrials) {
  auto dir = fresh_dir("resume");
  auto spec = two_cells(2);
  auto first = run(spec, dir);
  EXPECT_EQ(first.ran, 4u);
  EXPECT_EQ(first.skipped, 0u);
  auto before = study::load_results(dir);
  auto second = run(spec, dir);
  EXPECT_EQ(second.ran, 0u);
  EXPECT_EQ(second.skipped, 4u);
  auto after = study::load_results(dir);
  ASSERT_EQ(after.trials.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(after.trials[i].digest, before.trials[i].digest);
    EXPECT_EQ(after.trials[i].wall_s, before.trials[i].wall_s);  // untouched rows
  }
  EXPECT_EQ(after.cells, (std::vector<std::string>{"a", "b"}));
}

TEST(StoreResume, FailedTrialsAreReRun) {
  auto dir = fresh_dir("rerun_failed");
  auto spec = two_cells(1);
  run(spec, dir);
  {
    // Mark one trial failed, as a wall-limit failure of a loaded machine would.
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open((dir + "/results.sqlite").c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, "UPDATE trials SET status='failed', error='x' WHERE ord=1", nullptr,
                           nullptr, nullptr),
              SQLITE_OK);
    sqlite3_close(db);
  }
  auto again = run(spec, dir);
  EXPECT_EQ(again.ran, 1u);
  EXPECT_EQ(again.skipped, 1u);
  auto out = study::load_results(dir);
  EXPECT_EQ(out.trials[1].status, "done");
  EXPECT_EQ(out.trials[1].error, "");
}

TEST(StoreResume, SecondWriterIsRefused) {
  auto dir = fresh_dir("lock");
  study::Store holder(dir, study::Store::Mode::write);
  try {
    study::Store second(dir, study::Store::Mode::write);
    FAIL() << "a second writer was allowed";
  } catch (const BadInput& e) {
    std::string msg = e.what();
    EXPECT_NE(msg.find("another `erts run` (pid " + std::to_string(::getpid()) + ")"),
              std::string::npos)
        << msg;
  }
  // Readers (reports, verify) are not blocked.
  holder.begin_study(testkit::make_spec({}, 1));
  EXPECT_NO_THROW(study::load_results(dir));
}

TEST(StoreResume, LockIsReleasedWithTheWriter) {
  auto dir = fresh_dir("unlock");
  { study::Store a(dir, study::Store::Mode::write); }
  EXPECT_NO_THROW(study::Store(dir, study::Store::Mode::write));
}

TEST(StoreResume, MoreSeedsExtendTheStudy) {
  auto dir = fresh_dir("superset");
  run(two_cells(1), dir);
  auto ext = run(two_cells(3), dir);
  EXPECT_EQ(ext.skipped, 2u);
  EXPECT_EQ(ext.ran, 4u);
  auto out = study::load_results(dir);
  ASSERT_EQ(out.trials.size(), 6u);
  // Design order (cell-major) after the extension.
  EXPECT_EQ(out.trials[0].cell, "a");
  EXPECT_EQ(out.trials[2].cell, "a");
  EXPECT_EQ(out.trials[3].cell, "b");
  EXPECT_EQ(out.trials[2].seed, 2u);
}

TEST(StoreResume, AChangedManifestIsRefused) {
  auto dir = fresh_dir("changed");
  run(two_cells(2), dir);
  // Fewer seeds: stored trials would not belong to the study.
  EXPECT_THROW(run(two_cells(1), dir), BadInput);
  // A different eval protocol.
  auto spec = two_cells(3);
  spec.eval.episodes = 5;
  try {
    run(spec, dir);
    FAIL();
  } catch (const BadInput& e) {
    EXPECT_NE(std::string(e.what()).find("evaluation protocol"), std::string::npos) << e.what();
  }
  // Another study name.
  auto other = two_cells(3);
  other.name = "other";
  EXPECT_THROW(run(other, dir), BadInput);
  // Nothing was changed by the refusals.
  EXPECT_EQ(study::load_results(dir).trials.size(), 4u);
}

TEST(StoreResume, ReadingAMissingStoreIsBadInput) {
  EXPECT_THROW(study::load_results(fresh_dir("missing")), BadInput);
}

// A SIGKILLed `erts run` can leave a worker alive for a moment that still shares its lock (fork
// to forget_in_child, or PR_SET_PDEATHSIG not yet delivered): the next run waits for it when the
// recorded owner is gone, instead of refusing. A live owner is still refused at once
// (SchedulerSmoke.ASecondRunOnTheSameDirectoryIsRefused).
TEST(StoreResume, ALockLeftByADeadOwnersWorkerIsWaitedFor) {
  auto dir = fresh_dir("orphan_lock");
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t owner = ::fork();
  ASSERT_GE(owner, 0);
  if (owner == 0) {
    study::Store s(dir, study::Store::Mode::write);  // the owner: writes its pid, holds the lock
    if (::fork() == 0) {  // its worker: keeps the shared lock for 300 ms, then exits
      ::close(ready[0]);
      if (::write(ready[1], "x", 1) != 1) ::_exit(1);
      ::usleep(300000);
      ::_exit(0);
    }
    ::_exit(0);  // the owner dies first, as under SIGKILL (no destructor runs)
  }
  ::close(ready[1]);
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);  // the worker exists and holds the lock
  ::close(ready[0]);
  int st = 0;
  ::waitpid(owner, &st, 0);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_NO_THROW(study::Store(dir, study::Store::Mode::write));
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GT(waited, 0.05) << "the worker's lock was not in the way: the test tests nothing";
  fs::remove_all(dir);
}
