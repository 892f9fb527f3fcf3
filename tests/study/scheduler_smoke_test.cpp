// End-to-end on build/erts with manifests/smoke.yaml (CartPole-v1 DQN, 3 variants x 2 seeds):
// digests equal the committed goldens and do not depend on --jobs; verify passes and catches an
// altered digest; a SIGKILLed run resumes to the same tables and digests; a second writer is
// refused with exit 2; failed trials give exit 1 naming them; bad input writes nothing.
//
// Goldens: tests/golden/smoke_digests.json. They change whenever a trial's numbers change on
// purpose (a new agent default, a fixed bug): regenerate them with scripts/update-goldens
// (runs this test with ERTS_UPDATE_GOLDENS=1) and commit them with the change that moved them.
#include <gtest/gtest.h>

#include "components/nn/kernels.hpp"
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "study/store.hpp"
#include "tests/common/erts_process.hpp"

namespace fs = std::filesystem;
using namespace erts;
using erts_test::digests;
using erts_test::q;
using erts_test::run_erts;
using erts_test::slurp;
using erts_test::stored_rows;

namespace {

std::string fresh_dir(const std::string& name) { return erts_test::fresh_dir("smoke_" + name); }

const std::string kManifest = std::string(ERTS_SOURCE_DIR) + "/manifests/smoke.yaml";
const std::string kGoldens = std::string(ERTS_SOURCE_DIR) + "/tests/golden/smoke_digests.json";

// tables/trials.csv without its wall_s column (wall times differ between runs by nature).
std::string trials_csv_without_wall(const std::string& dir) {
  std::istringstream in(slurp(fs::path(dir) / "tables" / "trials.csv"));
  std::string line, out;
  int wall_col = -1;
  while (std::getline(in, line)) {
    std::vector<std::string> cols;
    std::stringstream ls(line);
    std::string c;
    while (std::getline(ls, c, ',')) cols.push_back(c);
    if (wall_col < 0)
      for (std::size_t i = 0; i < cols.size(); ++i)
        if (cols[i] == "wall_s") wall_col = static_cast<int>(i);
    for (std::size_t i = 0; i < cols.size(); ++i)
      if (static_cast<int>(i) != wall_col) out += cols[i] + ",";
    out += "\n";
  }
  return out;
}

}  // namespace

TEST(SchedulerSmoke, DigestsMatchGoldensWithOneAndTwoJobs) {
  auto d1 = fresh_dir("jobs1"), d2 = fresh_dir("jobs2");
  auto r1 = run_erts("run " + q(kManifest) + " --out " + q(d1) + " --jobs 1");
  ASSERT_EQ(r1.rc, 0) << r1.err;
  auto r2 = run_erts("run " + q(kManifest) + " --out " + q(d2) + " --jobs 2");
  ASSERT_EQ(r2.rc, 0) << r2.err;
  auto a = digests(d1);
  ASSERT_EQ(a.size(), 6u);
  EXPECT_EQ(a, digests(d2));
  EXPECT_EQ(slurp(fs::path(d1) / "tables" / "smoke.csv"), slurp(fs::path(d2) / "tables" / "smoke.csv"));

  ERTS_EXPECT_GOLDEN_DIGESTS(a, kGoldens, "smoke.yaml");
}

// The determinism contract across machines: nn's kernels forced to SSE2 (what a CPU without
// AVX2 or AVX-512 runs; ERTS_NN_ISA) give the same trial digests as the goldens, which this
// machine records with its widest ISA; AVX2 too where the CPU has it.
TEST(SchedulerSmoke, DigestsMatchGoldensOnEveryNnKernelIsa) {
  for (const char* isa : {"sse2", "avx2"}) {
    if (std::string(isa) == "avx2" && !erts::nn::kernel::isa_supported(erts::nn::kernel::Isa::avx2)) continue;
    auto d = fresh_dir(std::string("isa_") + isa);
    auto r = run_erts("run " + q(kManifest) + " --out " + q(d) + " --jobs 2", "",
                      {{"ERTS_NN_ISA", isa}});
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_EQ(r.err.find("ERTS_NN_ISA"), std::string::npos) << r.err;
    const auto prov = erts_test::slurp(fs::path(d) / "report.md");
    EXPECT_NE(prov.find(std::string("| nn_kernels | ") + (std::string(isa) == "sse2" ? "sse2" : "avx2") + " |"),
              std::string::npos)
        << "the report's provenance names the ISA used";
    if (std::getenv("ERTS_UPDATE_GOLDENS")) continue;
    ERTS_EXPECT_GOLDEN_DIGESTS(digests(d), kGoldens, "smoke.yaml");
  }
}

TEST(SchedulerSmoke, VerifyPassesThenFailsOnAnAlteredDigest) {
  auto dir = fresh_dir("verify");
  auto r = run_erts("run " + q(kManifest) + " --out " + q(dir) + " --jobs 2 --seeds 1");
  ASSERT_EQ(r.rc, 0) << r.err;
  auto v = run_erts("verify " + q(dir) + " --jobs 2");
  EXPECT_EQ(v.rc, 0) << v.out << v.err;
  EXPECT_NE(v.err.find("3 of 3 stored trial(s) re-run, every digest bit-identical"), std::string::npos) << v.err;

  auto stored = study::load_results(dir);
  ASSERT_EQ(stored.trials.size(), 3u);
  {
    study::Store s(dir, study::Store::Mode::write);
    s.set_digest(stored.trials[1].trial_id, "deadbeefdeadbeef");
  }
  auto bad = run_erts("verify " + q(dir) + " --jobs 2");
  EXPECT_EQ(bad.rc, 1) << bad.err;
  EXPECT_NE(bad.err.find("1 of 3 trial(s) differ"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find(stored.trials[1].cell + " seed 0 (" + stored.trials[1].trial_id +
                         "): stored deadbeefdeadbeef, now " + stored.trials[1].digest),
            std::string::npos)
      << bad.err;

  // --trials 1 re-runs only the first trial of the design order, which is untouched; the
  // altered digest is still caught, since every stored digest is recomputed from the stored
  // curves and parameters.
  auto one = run_erts("verify " + q(dir) + " --trials 1");
  EXPECT_EQ(one.rc, 1) << one.err;
  EXPECT_NE(one.err.find("1 of 3 trial(s) differ (1 re-run)"), std::string::npos) << one.err;
  EXPECT_NE(one.err.find("(" + stored.trials[1].trial_id + "): stored digest deadbeefdeadbeef, "
                         "but its stored curves and parameters give " + stored.trials[1].digest),
            std::string::npos)
      << one.err;
}

// Runs `sql` with one blob parameter (or none) on DIR/results.sqlite.
void sql_on_store(const std::string& dir, const std::string& sql,
                  const std::vector<double>* blob = nullptr) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((fs::path(dir) / "results.sqlite").c_str(), &db), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  if (blob)
    sqlite3_bind_blob(st, 1, blob->data(), static_cast<int>(blob->size() * sizeof(double)),
                      SQLITE_TRANSIENT);
  EXPECT_EQ(sqlite3_step(st), SQLITE_DONE) << sqlite3_errmsg(db);
  EXPECT_EQ(sqlite3_changes(db), 1) << sql;
  sqlite3_finalize(st);
  sqlite3_close(db);
}

// The final parameters are stored, so a stored digest can be recomputed from the store: an
// edited eval_return curve (in a copy of a store) fails verify and makes report refuse, both
// naming the trial; the untouched original still verifies and reports.
TEST(SchedulerSmoke, AnEditedCurveFailsVerifyAndReport) {
  auto dir = fresh_dir("edit_src"), copy = fresh_dir("edit_copy");
  auto r = run_erts("run " + q(kManifest) + " --out " + q(dir) + " --jobs 2 --seeds 1");
  ASSERT_EQ(r.rc, 0) << r.err;
  auto stored = study::load_results(dir);
  ASSERT_EQ(stored.trials.size(), 3u);
  for (const auto& t : stored.trials) {
    EXPECT_TRUE(t.params_stored);
    EXPECT_FALSE(t.params.empty()) << t.cell;
    EXPECT_EQ(trial_digest(t.log, t.params), t.digest) << t.cell;
  }
  fs::copy(dir, copy, fs::copy_options::recursive);
  const TrialResult& t = stored.trials[2];
  std::vector<double> y = t.log.find("eval_return")->y;
  y.back() += 100;  // a better final evaluation, as a hand edit would make it
  sql_on_store(copy, "UPDATE curves SET y = ? WHERE trial_id = '" + t.trial_id +
                         "' AND name = 'eval_return'", &y);

  auto v = run_erts("verify " + q(copy) + " --jobs 2");
  EXPECT_EQ(v.rc, 1) << v.err;
  EXPECT_NE(v.err.find("1 of 3 trial(s) differ"), std::string::npos) << v.err;
  EXPECT_NE(v.err.find(t.cell + " seed 0 (" + t.trial_id + "): stored digest " + t.digest +
                       ", but its stored curves and parameters give "),
            std::string::npos)
      << v.err;
  auto rep = run_erts("report " + q(copy));
  EXPECT_EQ(rep.rc, 1) << rep.err;
  EXPECT_NE(rep.err.find("refusing to report"), std::string::npos) << rep.err;
  EXPECT_NE(rep.err.find(t.trial_id), std::string::npos) << rep.err;

  EXPECT_EQ(run_erts("verify " + q(dir) + " --jobs 2").rc, 0);
  auto good = run_erts("report " + q(dir));
  EXPECT_EQ(good.rc, 0) << good.err;
}

// verify re-runs each trial from its own stored configuration: a trial whose stored config row
// was edited differs, and its sibling (same cell, other seed) does not.
TEST(SchedulerSmoke, VerifyRerunsEachTrialFromItsOwnConfiguration) {
  auto dir = fresh_dir("own_config");
  auto r = run_erts("run " + q(kManifest) + " --out " + q(dir) + " --jobs 2 --seeds 2 " +
                    "--set budget.env_steps=600");
  ASSERT_EQ(r.rc, 0) << r.err;
  auto stored = study::load_results(dir);
  ASSERT_EQ(stored.trials.size(), 6u);
  const TrialResult& a = stored.trials[0];  // the first trial of its cell
  const TrialResult* sibling = nullptr;
  for (const auto& t : stored.trials)
    if (t.cell_id == a.cell_id && t.trial_id != a.trial_id) sibling = &t;
  ASSERT_NE(sibling, nullptr);
  nlohmann::json cfg = a.config;
  cfg["budget"]["env_steps"] = "500";
  sql_on_store(dir, "UPDATE trials SET config = '" + cfg.dump() + "' WHERE trial_id = '" +
                        a.trial_id + "'");
  auto v = run_erts("verify " + q(dir) + " --jobs 2");
  EXPECT_EQ(v.rc, 1) << v.err;
  EXPECT_NE(v.err.find("1 of 6 trial(s) differ"), std::string::npos) << v.err;
  EXPECT_NE(v.err.find("(" + a.trial_id + "): stored " + a.digest + ", now "), std::string::npos)
      << v.err;
  EXPECT_EQ(v.err.find(sibling->trial_id), std::string::npos) << v.err;
}

// Runs `shell` (a bash command line) and captures its stderr.
erts_test::ProcessOut run_shell(const std::string& shell) {
  const std::string err = fresh_dir("shell") + ".err";
  const std::string cmd = "bash -c " + q(shell) + " >/dev/null 2>" + q(err);
  const int st = std::system(cmd.c_str());
  erts_test::ProcessOut o;
  o.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  o.err = slurp(err);
  fs::remove(err);
  return o;
}

// A store that cannot be written (here: the file-size limit, as a full disk) is named with its
// path, exit 2, and the trials stored before are kept: the same command resumes.
TEST(SchedulerSmoke, AFullDiskIsNamedAndLosesNothing) {
  auto dir = fresh_dir("full");
  auto r = run_erts("run " + q(kManifest) + " --out " + q(dir) + " --jobs 2 --seeds 1");
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto before = digests(dir);
  ASSERT_EQ(before.size(), 3u);
  // 64 KiB per file: the extension's first trial (its curves and parameters) exceeds it.
  auto full = run_shell("ulimit -f 64; exec " + q(ERTS_BINARY) + " run " +
                        q(kManifest) + " --out " + q(dir) + " --jobs 2 --seeds 2");
  EXPECT_EQ(full.rc, 2) << full.err;
  EXPECT_NE(full.err.find((fs::path(dir) / "results.sqlite").string() + ": cannot "),
            std::string::npos) << full.err;
  EXPECT_NE(full.err.find("the disk is full (or the file size limit is reached)"),
            std::string::npos) << full.err;
  EXPECT_NE(full.err.find("the 3 trial(s) stored before are kept"), std::string::npos) << full.err;
  EXPECT_EQ(full.err.find("cannot rollback"), std::string::npos) << full.err;
  EXPECT_EQ(digests(dir), before);  // nothing stored is lost
  auto again = run_erts("run " + q(kManifest) + " --out " + q(dir) + " --jobs 2 --seeds 2");
  EXPECT_EQ(again.rc, 0) << again.err;
  EXPECT_NE(again.err.find("3 already done (skipped)"), std::string::npos) << again.err;
}

// SIGINT and SIGTERM stop the run, say what is stored, and end by the signal; the same command
// resumes.
TEST(SchedulerSmoke, InterruptedRunSaysWhatIsStored) {
  for (int sig : {SIGINT, SIGTERM}) {
    auto dir = fresh_dir("interrupted" + std::to_string(sig));
    const std::string log = dir + ".log";
    pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      std::freopen(log.c_str(), "w", stderr);
      ::execl(ERTS_BINARY, ERTS_BINARY, "run", kManifest.c_str(), "--out", dir.c_str(), "--jobs",
              "1", static_cast<char*>(nullptr));
      ::_exit(127);
    }
    auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (stored_rows(dir) < 1 && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ::kill(pid, sig);
    int st = 0;
    ::waitpid(pid, &st, 0);
    ASSERT_TRUE(WIFSIGNALED(st)) << "the run ended before it was interrupted";
    EXPECT_EQ(WTERMSIG(st), sig);
    const std::size_t n = stored_rows(dir);
    EXPECT_LT(n, 6u);
    const std::string err = slurp(log);
    EXPECT_NE(err.find("erts: interrupted: " + std::to_string(n) +
                       " of 6 trials stored; rerun the same command to resume"),
              std::string::npos)
        << err;
    auto again = run_erts("run " + q(kManifest) + " --out " + q(dir) + " --jobs 2");
    EXPECT_EQ(again.rc, 0) << again.err;
    EXPECT_NE(again.err.find(std::to_string(n) + " already done (skipped)"), std::string::npos)
        << again.err;
    fs::remove(log);
  }
}

// A Ctrl-C that lands just as the last trial finished (ERTS_FAULT=pool-done-sigint: the run
// signals itself at that moment) ends the run by SIGINT too, with every trial stored; the
// rerun writes the report.
TEST(SchedulerSmoke, ASignalAsTheLastTrialFinishesEndsTheRunByIt) {
  auto dir = fresh_dir("interrupted_at_end");
  const std::string log = dir + ".log";
  pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::freopen(log.c_str(), "w", stderr);
    ::setenv("ERTS_FAULT", "pool-done-sigint:1", 1);
    ::execl(ERTS_BINARY, ERTS_BINARY, "run", kManifest.c_str(), "--out", dir.c_str(), "--jobs",
            "2", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int st = 0;
  ::waitpid(pid, &st, 0);
  ASSERT_TRUE(WIFSIGNALED(st)) << "exit status " << st << ": " << slurp(log);
  EXPECT_EQ(WTERMSIG(st), SIGINT);
  EXPECT_EQ(stored_rows(dir), 6u);
  EXPECT_NE(slurp(log).find("erts: interrupted after every trial finished: 6 of 6 trials stored; "
                            "rerun the same command to write the report"),
            std::string::npos)
      << slurp(log);
  EXPECT_FALSE(fs::exists(dir + "/report.md"));
  auto again = run_erts("run " + q(kManifest) + " --out " + q(dir) + " --jobs 2");
  EXPECT_EQ(again.rc, 0) << again.err;
  EXPECT_NE(again.err.find("6 already done (skipped)"), std::string::npos) << again.err;
  EXPECT_TRUE(fs::exists(dir + "/report.md"));
  fs::remove(log);
}

// Messages a person can act on.
TEST(SchedulerSmoke, FlagsAndPathsSayWhatIsWrong) {
  auto dir = fresh_dir("flags");
  for (const char* flag : {"--seeds 0", "--jobs 0"}) {
    auto r = run_erts("run " + q(kManifest) + " --out " + q(dir) + " " + flag);
    EXPECT_EQ(r.rc, 2) << flag;
    EXPECT_NE(r.err.find("must be at least 1"), std::string::npos) << flag << ": " << r.err;
    EXPECT_EQ(r.err.find("1.79769"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir));
  }
  auto v = run_erts("verify " + q(dir) + " --jobs 0");
  EXPECT_NE(v.err.find("must be at least 1"), std::string::npos) << v.err;

  auto typo = run_erts("explain " + q(kManifest) + " --set temperature.typ=fixed");
  EXPECT_EQ(typo.rc, 2);
  EXPECT_NE(typo.err.find("(did you mean 'type'?)"), std::string::npos) << typo.err;

  // A bare manifest name with include:, from the manifests folder.
  auto bare = run_shell("cd " + q(std::string(ERTS_SOURCE_DIR) + "/manifests") + " && " +
                        q(ERTS_BINARY) + " explain smoke.yaml");
  EXPECT_EQ(bare.rc, 0) << bare.err;

  // More workers than cores: allowed, said once.
  const unsigned cores = std::thread::hardware_concurrency();
  auto many = run_erts("run " + q(kManifest) + " --out " + q(dir) + " --seeds 1 --set " +
                       "budget.env_steps=300 --jobs " + std::to_string(cores + 1));
  EXPECT_EQ(many.rc, 0) << many.err;
  const std::string warn = "is more than this machine's " + std::to_string(cores) + " core(s)";
  const auto at = many.err.find(warn);
  EXPECT_NE(at, std::string::npos) << many.err;
  EXPECT_EQ(many.err.find(warn, at + 1), std::string::npos) << many.err;
}

// `erts report <suite folder>` regenerates every study's report and the suite's, byte for byte.
TEST(SchedulerSmoke, ReportOnASuiteFolderRegeneratesTheSuiteReport) {
  auto dir = fresh_dir("suite");
  const std::string suite = dir + ".yaml";
  std::ofstream(suite) << "suite: mini\ntitle: \"Mini suite\"\nstudies: [" << kManifest << "]\n";
  auto r = run_erts("run " + q(suite) + " --out " + q(dir) + " --jobs 2 --seeds 1 --set " +
                    "budget.env_steps=300");
  ASSERT_EQ(r.rc, 0) << r.err;
  const std::string suite_md = slurp(fs::path(dir) / "report.md");
  const std::string study_md = slurp(fs::path(dir) / "smoke" / "report.md");
  ASSERT_FALSE(suite_md.empty());
  fs::remove(fs::path(dir) / "report.md");
  fs::remove(fs::path(dir) / "smoke" / "report.md");
  auto rep = run_erts("report " + q(dir));
  EXPECT_EQ(rep.rc, 0) << rep.err;
  EXPECT_EQ(slurp(fs::path(dir) / "report.md"), suite_md);
  EXPECT_EQ(slurp(fs::path(dir) / "smoke" / "report.md"), study_md);
  fs::remove(suite);
}

TEST(SchedulerSmoke, KilledRunResumesToIdenticalTablesAndDigests) {
  auto clean = fresh_dir("clean"), killed = fresh_dir("killed");
  auto r = run_erts("run " + q(kManifest) + " --out " + q(clean) + " --jobs 2");
  ASSERT_EQ(r.rc, 0) << r.err;

  pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::string log = killed + ".log";
    std::freopen(log.c_str(), "w", stderr);
    ::execl(ERTS_BINARY, ERTS_BINARY, "run", kManifest.c_str(), "--out", killed.c_str(), "--jobs",
            "1", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (stored_rows(killed) < 2 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ::kill(pid, SIGKILL);
  int st = 0;
  ::waitpid(pid, &st, 0);
  ASSERT_TRUE(WIFSIGNALED(st)) << "the run ended before it was killed";
  std::size_t partial = stored_rows(killed);
  ASSERT_GE(partial, 2u);
  ASSERT_LT(partial, 6u);

  auto again = run_erts("run " + q(kManifest) + " --out " + q(killed) + " --jobs 2");
  ASSERT_EQ(again.rc, 0) << again.err;
  EXPECT_NE(again.err.find(std::to_string(partial) + " already done (skipped)"), std::string::npos) << again.err;
  EXPECT_EQ(digests(clean), digests(killed));
  EXPECT_EQ(slurp(fs::path(clean) / "tables" / "smoke.csv"), slurp(fs::path(killed) / "tables" / "smoke.csv"));
  EXPECT_EQ(trials_csv_without_wall(clean), trials_csv_without_wall(killed));
  fs::remove(killed + ".log");
}

TEST(SchedulerSmoke, ASecondRunOnTheSameDirectoryIsRefused) {
  auto dir = fresh_dir("locked");
  study::Store holder(dir, study::Store::Mode::write);  // what a running `erts run` holds
  auto r = run_erts("run " + q(kManifest) + " --out " + q(dir) + " --jobs 1 --seeds 1");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("another `erts run` (pid " + std::to_string(::getpid()) + ") is writing to this directory"),
            std::string::npos)
      << r.err;
}

TEST(SchedulerSmoke, FailedTrialsAreNamedAndExitOne) {
  auto dir = fresh_dir("failed");
  auto r = run_erts("run " + q(kManifest) + " --out " + q(dir) + " --jobs 2 --seeds 1 --set budget.wall_s=0.001");
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_NE(r.err.find("3 trial(s) failed"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("Fixed tau=1.0 seed 0"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("wall-time limit exceeded"), std::string::npos) << r.err;
  auto res = study::load_results(dir);
  ASSERT_EQ(res.trials.size(), 3u);
  for (const auto& t : res.trials) {
    EXPECT_EQ(t.status, "failed");
    EXPECT_NE(t.error.find("wall-time limit exceeded"), std::string::npos);
  }
  // The report is written for a failed study too.
  EXPECT_TRUE(fs::exists(fs::path(dir) / "report.md"));
}

TEST(SchedulerSmoke, BadInputWritesNothing) {
  auto dir = fresh_dir("bad");
  auto r = run_erts("run " + q(kManifest) + " --out " + q(dir) + " --set agent.no_such_key=1");
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_FALSE(fs::exists(dir));
  auto v = run_erts("verify " + q(dir));
  EXPECT_EQ(v.rc, 2) << v.err;
  EXPECT_FALSE(fs::exists(dir));
  auto j = run_erts("run " + q(kManifest) + " --out " + q(dir) + " --jobs 0");
  EXPECT_EQ(j.rc, 2) << j.err;
  EXPECT_FALSE(fs::exists(dir));
}
