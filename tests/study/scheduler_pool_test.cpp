// The forked worker pool: results independent of --jobs, worker crashes and runaway trials
// become failed trials, a SIGKILLed run resumes to the same results, verify catches changes.
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <thread>

#include "study/progress.hpp"
#include "study/scheduler.hpp"
#include "study/store.hpp"
#include "tests/common/erts_process.hpp"
#include "tests/study/runner_testkit.hpp"

using namespace erts;
namespace fs = std::filesystem;

namespace {

std::string fresh_dir(const std::string& name) { return erts_test::fresh_dir("sched_" + name); }

study::RunSummary run(const study::StudySpec& spec, const std::string& dir, int jobs) {
  return testkit::run_quietly(spec, dir, jobs);
}

std::map<std::string, std::string> digests(const std::string& dir) {
  std::map<std::string, std::string> d;
  for (const auto& t : study::load_results(dir).trials) d[t.trial_id] = t.status + ":" + t.digest;
  return d;
}

study::StudySpec three_cells(int seeds, const std::string& sleep_ms = "0") {
  return testkit::make_spec(
      {testkit::make_cell("a", {{"sleep_ms", sleep_ms}}, {{"env_steps", "400"}}),
       testkit::make_cell("b", {{"lr", "0.02"}, {"sleep_ms", sleep_ms}}, {{"env_steps", "400"}}),
       testkit::make_cell("c", {{"lr", "0.3"}, {"sleep_ms", sleep_ms}}, {{"env_steps", "400"}})},
      seeds);
}

using erts_test::stored_rows;

}  // namespace

TEST(SchedulerPool, DigestsDoNotDependOnJobs) {
  auto spec = three_cells(3);
  auto d1 = fresh_dir("jobs1"), d2 = fresh_dir("jobs2"), d3 = fresh_dir("jobs3");
  run(spec, d1, 1);
  run(spec, d2, 2);
  run(spec, d3, 3);
  auto a = digests(d1);
  EXPECT_EQ(a.size(), 9u);
  EXPECT_EQ(a, digests(d2));
  EXPECT_EQ(a, digests(d3));
  // Stored in design order whatever the completion order.
  auto r = study::load_results(d2);
  auto trials = spec.trials();
  for (std::size_t i = 0; i < trials.size(); ++i) EXPECT_EQ(r.trials[i].trial_id, trials[i].id);
}

TEST(SchedulerPool, FailedTrialsAreRecordedAndTheStudyGoesOn) {
  auto spec = testkit::make_spec(
      {testkit::make_cell("ok", {}, {{"env_steps", "300"}}),
       testkit::make_cell("nan", {{"nan_at", "150"}}, {{"env_steps", "300"}}),
       testkit::make_cell("crash", {{"crash_at", "50"}}, {{"env_steps", "300"}}),
       testkit::make_cell("throw", {{"throw_at", "10"}}, {{"env_steps", "300"}})},
      1);
  auto dir = fresh_dir("failed");
  auto sum = run(spec, dir, 2);
  ASSERT_EQ(sum.failed.size(), 3u);
  EXPECT_EQ(sum.failed[0].cell, "nan");
  EXPECT_EQ(sum.failed[0].error, "non-finite value in curve loss[14]");
  EXPECT_EQ(sum.failed[1].cell, "crash");
  EXPECT_NE(sum.failed[1].error.find("worker died: signal 6"), std::string::npos) << sum.failed[1].error;
  EXPECT_EQ(sum.failed[2].cell, "throw");
  auto out = study::load_results(dir);
  ASSERT_EQ(out.trials.size(), 4u);
  EXPECT_EQ(out.trials[0].status, "done");
  EXPECT_EQ(out.trials[1].status, "failed");
  EXPECT_EQ(out.trials[1].error, sum.failed[0].error);
  EXPECT_EQ(out.trials[2].error, sum.failed[1].error);
}

TEST(SchedulerPool, ARunawayWorkerIsKilledAtItsWallLimit) {
  // `hang` never calls the context, so only the parent's hard limit can stop it.
  auto spec = testkit::make_spec(
      {testkit::make_cell("hang", {{"hang", "true"}}, {{"env_steps", "100"}, {"wall_s", "0.2"}}),
       testkit::make_cell("ok", {}, {{"env_steps", "100"}})},
      1);
  auto dir = fresh_dir("hang");
  auto start = std::chrono::steady_clock::now();
  auto sum = run(spec, dir, 2);
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(sum.failed.size(), 1u);
  EXPECT_NE(sum.failed[0].error.find("wall-time limit exceeded: worker killed"), std::string::npos)
      << sum.failed[0].error;
  EXPECT_LT(s, 10.0);
}

TEST(SchedulerPool, KilledRunResumesToTheSameResults) {
  // Slow trials (~0.2 s each), 12 of them on 2 workers; the run is SIGKILLed once a few are
  // stored, then run again.
  auto spec = three_cells(4, "0.5");
  auto clean = fresh_dir("clean"), killed = fresh_dir("killed");
  run(spec, clean, 2);

  pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    run(spec, killed, 2);
    ::_exit(0);
  }
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (stored_rows(killed) < 3 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ::kill(pid, SIGKILL);
  int st = 0;
  ::waitpid(pid, &st, 0);
  ASSERT_TRUE(WIFSIGNALED(st)) << "the run finished before it was killed";
  std::size_t partial = stored_rows(killed);
  EXPECT_GE(partial, 3u);
  EXPECT_LT(partial, 12u);

  // The killed run's workers die with it and its lock is released: the rerun may start.
  auto sum = run(spec, killed, 2);
  EXPECT_EQ(sum.skipped, partial);
  EXPECT_EQ(sum.ran, 12u - partial);
  EXPECT_EQ(digests(clean), digests(killed));
  auto a = study::load_results(clean), b = study::load_results(killed);
  for (std::size_t i = 0; i < a.trials.size(); ++i) {
    EXPECT_EQ(a.trials[i].log.curves().size(), b.trials[i].log.curves().size());
    for (const auto& [name, s] : a.trials[i].log.curves()) {
      EXPECT_EQ(s.x, b.trials[i].log.find(name)->x);
      EXPECT_EQ(s.y, b.trials[i].log.find(name)->y);
    }
  }
}

TEST(SchedulerPool, VerifyPassesThenCatchesAnAlteredDigest) {
  auto spec = three_cells(2);
  auto dir = fresh_dir("verify");
  run(spec, dir, 2);
  std::ostringstream out;
  auto ok = study::verify_study(dir, 0, testkit::registries(), 2, out);
  EXPECT_EQ(ok.checked, 6u);
  EXPECT_TRUE(ok.mismatches.empty()) << out.str();

  auto stored = study::load_results(dir);
  {
    study::Store s(dir, study::Store::Mode::write);
    s.set_digest(stored.trials[4].trial_id, "0000000000000000");
  }
  std::ostringstream out2;
  auto bad = study::verify_study(dir, 0, testkit::registries(), 2, out2);
  ASSERT_EQ(bad.mismatches.size(), 1u) << out2.str();
  EXPECT_NE(bad.mismatches[0].find(stored.trials[4].trial_id), std::string::npos);
  EXPECT_NE(bad.mismatches[0].find("stored 0000000000000000, now " + stored.trials[4].digest),
            std::string::npos)
      << bad.mismatches[0];

  // --trials K: K trials spread over the design order.
  std::ostringstream out3;
  auto some = study::verify_study(dir, 2, testkit::registries(), 1, out3);
  EXPECT_EQ(some.checked, 2u);
}

TEST(SchedulerPool, ResultEncodingIsExact) {
  TrialResult r;
  r.trial_id = "t";
  r.seed = 7;
  r.status = "done";
  r.factors = {{"f", "x"}};
  r.config = {{"a", {{"b", "1"}}}};
  r.log.series("y").add(1, 0.1 + 0.2);
  r.log.series("y").add(2, NAN);
  r.log.series("y").add(3, 5e-324);
  auto back = study::decode_result(study::encode_result(r));
  EXPECT_EQ(back.log.find("y")->y[0], 0.1 + 0.2);
  EXPECT_TRUE(std::isnan(back.log.find("y")->y[1]));
  EXPECT_EQ(back.log.find("y")->y[2], 5e-324);
  EXPECT_EQ(back.factors, r.factors);
  EXPECT_EQ(back.config, r.config);
  EXPECT_THROW(study::decode_result({0xff, 0x00}), std::exception);
  // The final parameters travel bit for bit too (the store keeps them for the digest).
  r.params = {0.1 + 0.2, -0.0, 5e-324, NAN};
  auto withp = study::decode_result(study::encode_result(r));
  ASSERT_EQ(withp.params.size(), 4u);
  for (int i = 0; i < 4; ++i)
    EXPECT_EQ(std::memcmp(&withp.params[i], &r.params[i], sizeof(double)), 0) << i;
}

// The stored parameters give back the stored digest; a store without the parameters table
// (written by an older erts) loads with params_stored false and is not checked.
TEST(SchedulerPool, StoredParametersReproduceTheDigest) {
  auto spec = three_cells(1);
  auto dir = fresh_dir("params");
  run(spec, dir, 1);
  auto stored = study::load_results(dir);
  ASSERT_FALSE(stored.trials.empty());
  EXPECT_TRUE(study::check_stored_digests(stored).mismatches.empty());
  EXPECT_EQ(study::check_stored_digests(stored).unchecked, 0u);
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open((fs::path(dir) / "results.sqlite").c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, "DROP TABLE params", nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(db);
  }
  auto old = study::load_results(dir);
  EXPECT_EQ(study::check_stored_digests(old).unchecked, old.trials.size());
  for (const auto& t : old.trials) EXPECT_FALSE(t.params_stored);
}

// Off a terminal (a log, a Slurm job's output) each finished trial is one line that ends with
// the elapsed time and the ETA, so that a tail of the log says how long the rest will take.
TEST(SchedulerPool, ProgressLinesInALogEndWithTheEta) {
  std::ostringstream sink;
  study::Progress p(sink, false, 4, 1);
  TrialResult r;
  r.cell = "ppo";
  r.seed = 0;
  r.status = "done";
  r.env_steps = 2048;
  r.digest = "0123456789abcdef";
  p.finished(r);
  const std::string out = sink.str();
  EXPECT_NE(out.find("erts: 4 trial(s) to run, 1 already done (skipped)\n"), std::string::npos) << out;
  EXPECT_NE(out.find("[1/4] done   ppo seed 0"), std::string::npos) << out;
  const auto eta = out.find(" elapsed, ETA ");
  ASSERT_NE(eta, std::string::npos) << out;
  EXPECT_NE(out.find(")\n", eta), std::string::npos) << out;
  EXPECT_EQ(out.find("--:--", eta), std::string::npos) << "one trial done gives an ETA: " << out;
}

// The progress bar fits the terminal: never wider than width - 1 columns (counting a UTF-8
// label's characters), the counts and ETA kept, env steps/s shown once a trial is done.
TEST(SchedulerPool, ProgressBarFitsTheTerminal) {
  std::ostringstream sink;
  study::Progress p(sink, true, 10, 0);
  TrialResult r;
  r.cell = "ERTS \xcf\x84=0.1 with a very long variant name that goes on and on and on";
  r.seed = 3;
  r.status = "done";
  r.env_steps = 5000;
  r.log.series("eval_return").add(1, 42);
  p.finished(r);
  auto columns = [](const std::string& s) {
    std::size_t n = 0;
    for (unsigned char c : s) n += (c & 0xC0) != 0x80;
    return n;
  };
  for (std::size_t w : {40u, 80u, 120u}) {
    const std::string line = p.line(1, w);
    EXPECT_LE(columns(line), w - 1) << line;
    EXPECT_NE(line.find("1/10"), std::string::npos) << line;
    EXPECT_NE(line.find("ETA"), std::string::npos) << line;
    if (w >= 80) {
      EXPECT_NE(line.find("steps/s"), std::string::npos) << line;
    }
  }
}
