// The Slurm backend (study/slurm.hpp) against a real single-node Slurm: tests/slurm/
// slurm-fixture.sh, started and stopped by ctest as the fixture `slurm` (CMakeLists.txt), so it
// is stopped even when a test here fails. The smoke study through `--backend slurm` gives the
// local run's digests and report; a rerun submits nothing once all is done, and nothing a
// queued or running array will run (only a cancelled task's trials, its merge job waiting for
// both arrays); a cancelled task is resumed by a rerun with nothing lost
// and nothing run twice; conflicting shards are an error naming both; --dry-run writes a script
// `sbatch --test-only` accepts. No store in the folder uses WAL.
//
// Without the Slurm binaries the fixture fails (scripts/install-deps installs them), and so do
// these tests; ERTS_SKIP_SLURM_TESTS=1 skips them on purpose.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <thread>

#include "tests/common/erts_process.hpp"

namespace fs = std::filesystem;
using erts_test::q;

namespace {

const std::string kManifest = std::string(ERTS_SOURCE_DIR) + "/manifests/smoke.yaml";

bool skipped() {
  const char* s = std::getenv("ERTS_SKIP_SLURM_TESTS");
  return s && std::string(s) == "1";
}

struct Sh {
  int rc;
  std::string out;
};
Sh sh(const std::string& cmd) {
  Sh r{-1, {}};
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = pclose(p);
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

// SLURM_CONF of the fixture, from the state file slurm-fixture.sh start wrote.
class SlurmBackend : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (skipped()) return;
    std::ifstream f(ERTS_SLURM_FIXTURE_STATE);
    for (std::string line; std::getline(f, line);)
      if (line.rfind("export SLURM_CONF=", 0) == 0) conf_ = line.substr(18);
  }
  void SetUp() override {
    if (skipped()) GTEST_SKIP() << "ERTS_SKIP_SLURM_TESTS=1: the Slurm tests are skipped on purpose";
    for (const char* b : {"sbatch", "squeue", "scancel", "slurmctld", "slurmd", "munged"})
      ASSERT_EQ(sh(std::string("command -v ") + b + " || test -x /usr/sbin/" + b).rc, 0)
          << b << " is missing: install slurm-wlm and munge (scripts/install-deps does), or set "
             "ERTS_SKIP_SLURM_TESTS=1 to skip these tests on purpose";
    ASSERT_FALSE(conf_.empty()) << "no running fixture: " << ERTS_SLURM_FIXTURE_STATE
                                << " (ctest starts it: slurm_fixture_start)";
    ::setenv("SLURM_CONF", conf_.c_str(), 1);
  }

  // Waits until squeue lists none of `jobs` (a generous timeout, not a timed assertion).
  static void wait_for(const std::vector<std::string>& jobs) {
    std::string list;
    for (const auto& j : jobs) list += (list.empty() ? "" : ",") + j;
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::minutes(5);
    for (;;) {
      Sh s = sh("squeue -h -j " + list + " -o '%T'");
      // Gone, or listed only in a final state (squeue may show ended jobs for MinJobAge).
      if (s.rc == 0 && std::regex_replace(s.out, std::regex("(COMPLETED|CANCELLED|FAILED|TIMEOUT)[^\n]*\n?"), "")
                               .find_first_not_of(" \n") == std::string::npos)
        return;
      if (s.rc != 0 && s.out.find("Invalid job id") != std::string::npos) return;
      ASSERT_LT(std::chrono::steady_clock::now(), give_up) << "jobs " << list << " still queued: " << s.out;
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
    }
  }

  // "array_job N" / "merge_job M" lines of a submission's stdout.
  static std::string job_of(const erts_test::ProcessOut& o, const std::string& kind) {
    for (const auto& l : o.lines())
      if (l.rfind(kind + " ", 0) == 0) return l.substr(kind.size() + 1);
    return {};
  }

  static std::string submit(const std::string& dir, const std::string& extra,
                            erts_test::ProcessOut* out = nullptr) {
    auto o = erts_test::run_erts("run " + q(kManifest) + " --out " + q(dir) + " --backend slurm " + extra);
    if (out) *out = o;
    EXPECT_EQ(o.rc, 0) << o.err;
    return o.out;
  }

  static std::string conf_;
};
std::string SlurmBackend::conf_;

std::string local_dir() { return erts_test::fresh_dir("slurm_local"); }
std::string slurm_dir() { return erts_test::fresh_dir("slurm_study"); }

// report.md without what may differ between two runs of the same trials: wall times and the
// provenance table.
std::string normalized_report(const std::string& dir) {
  std::istringstream in(erts_test::slurp(dir + "/report.md"));
  std::string out;
  bool provenance = false, trials = false;
  static const std::regex wall("[0-9.]+ s of trial wall time");
  for (std::string l; std::getline(in, l);) {
    if (l.rfind("| provenance |", 0) == 0) provenance = true;
    if (provenance) {
      if (l.empty()) provenance = false;
      continue;
    }
    if (l.rfind("## Trials", 0) == 0) trials = true;
    l = std::regex_replace(l, wall, "X s of trial wall time");
    if (trials && l.rfind("| ", 0) == 0 && l.find("`") != std::string::npos) {
      // | cell | seed | status | wall s | env steps | env steps/s | digest |
      std::vector<std::string> f;
      std::istringstream cells(l);
      for (std::string c; std::getline(cells, c, '|');) f.push_back(c);
      if (f.size() >= 8) f[4] = f[6] = " X ";
      l.clear();
      for (std::size_t i = 0; i < f.size(); ++i) l += (i ? "|" : "") + f[i];
    }
    out += l + "\n";
  }
  return out;
}

// A table file with its wall_s column (CSV: the column headed wall_s) blanked.
std::string without_wall(const std::string& text) {
  std::istringstream in(text);
  std::string out, header;
  int col = -1;
  for (std::string l; std::getline(in, l);) {
    std::vector<std::string> f;
    std::istringstream cells(l);
    for (std::string c; std::getline(cells, c, ',');) f.push_back(c);
    if (header.empty()) {
      header = l;
      for (std::size_t i = 0; i < f.size(); ++i)
        if (f[i] == "wall_s") col = static_cast<int>(i);
    } else if (col >= 0 && static_cast<std::size_t>(col) < f.size()) {
      f[static_cast<std::size_t>(col)] = "X";
    }
    for (std::size_t i = 0; i < f.size(); ++i) out += (i ? "," : "") + f[i];
    out += "\n";
  }
  return out;
}

// Every SQLite store under `dir`, with its journal mode.
std::map<std::string, std::string> journal_modes(const std::string& dir) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().extension() != ".sqlite") continue;
    sqlite3* db = nullptr;
    sqlite3_open_v2(e.path().c_str(), &db, SQLITE_OPEN_READONLY, "unix-dotfile");
    sqlite3_stmt* s = nullptr;
    std::string mode = "?";
    if (sqlite3_prepare_v2(db, "PRAGMA journal_mode", -1, &s, nullptr) == SQLITE_OK &&
        sqlite3_step(s) == SQLITE_ROW)
      mode = reinterpret_cast<const char*>(sqlite3_column_text(s, 0));
    sqlite3_finalize(s);
    sqlite3_close(db);
    m[e.path().lexically_relative(dir).string()] = mode;
  }
  return m;
}

// trial id -> how many shards hold it as done, and the digests of results.sqlite.
std::map<std::string, int> done_in_shards(const std::string& dir) {
  std::map<std::string, int> n;
  for (const auto& e : fs::directory_iterator(dir + "/shards")) {
    if (e.path().extension() != ".sqlite") continue;
    sqlite3* db = nullptr;
    sqlite3_open_v2(e.path().c_str(), &db, SQLITE_OPEN_READONLY, "unix-dotfile");
    sqlite3_stmt* s = nullptr;
    if (sqlite3_prepare_v2(db, "SELECT trial_id FROM trials WHERE status = 'done'", -1, &s, nullptr) ==
        SQLITE_OK)
      while (sqlite3_step(s) == SQLITE_ROW) ++n[reinterpret_cast<const char*>(sqlite3_column_text(s, 0))];
    sqlite3_finalize(s);
    sqlite3_close(db);
  }
  return n;
}

// Every task and merge log of the study's submissions (slurm/<k>/logs/*.out), for a failure
// message: a trial missing from the shards is explained by its task's log.
std::string task_logs(const std::string& dir) {
  std::vector<fs::path> logs;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(dir + "/slurm", ec))
    if (e.path().extension() == ".out") logs.push_back(e.path());
  std::sort(logs.begin(), logs.end());
  std::string s;
  for (const auto& p : logs) s += "\n--- " + p.lexically_relative(dir).string() + "\n" + erts_test::slurp(p.string());
  return s;
}

int status_count(const std::string& status_out, const std::string& what) {
  std::smatch m;
  if (std::regex_search(status_out, m, std::regex("  " + what + " +([0-9]+)"))) return std::stoi(m[1]);
  return -1;
}

}  // namespace

TEST_F(SlurmBackend, DryRunWritesAScriptSbatchAccepts) {
  const std::string dir = erts_test::fresh_dir("slurm_dry");
  auto o = erts_test::run_erts("run " + q(kManifest) + " --out " + q(dir) +
                               " --backend slurm --dry-run --trials-per-task 4 --slurm time=10:00");
  ASSERT_EQ(o.rc, 0) << o.err;
  const std::string script = dir + "/slurm/1/array.sh";
  ASSERT_TRUE(fs::exists(script)) << o.err;
  const std::string text = erts_test::slurp(script);
  EXPECT_NE(text.find("#SBATCH --array=0-1"), std::string::npos) << text;  // 6 trials, 4 a task
  EXPECT_NE(text.find("#SBATCH --time=10:00"), std::string::npos) << text;
  Sh t = sh("sbatch --test-only " + q(script));
  EXPECT_EQ(t.rc, 0) << t.out;
  EXPECT_FALSE(fs::exists(dir + "/results.sqlite"));
  // Nothing submitted, so nothing queued.
  EXPECT_EQ(sh("squeue -h -n erts-smoke").out, "");
  fs::remove_all(dir);
}

TEST_F(SlurmBackend, SameDigestsAndReportAsLocalNoWalRerunSubmitsNothing) {
  const std::string local = local_dir(), dir = slurm_dir();
  auto l = erts_test::run_erts("run " + q(kManifest) + " --out " + q(local) + " --jobs 1");
  ASSERT_EQ(l.rc, 0) << l.err;

  erts_test::ProcessOut sub;
  submit(dir, "--trials-per-task 2", &sub);
  const std::string array = job_of(sub, "array_job"), merge = job_of(sub, "merge_job");
  ASSERT_FALSE(array.empty()) << sub.out << sub.err;
  ASSERT_FALSE(merge.empty()) << sub.out << sub.err;
  EXPECT_NE(sub.err.find("3 array task(s) for 6 trial(s)"), std::string::npos) << sub.err;
  wait_for({array, merge});

  ASSERT_TRUE(fs::exists(dir + "/results.sqlite")) << erts_test::slurp(dir + "/slurm/1/logs/merge-" + merge + ".out");
  EXPECT_EQ(erts_test::digests(dir), erts_test::digests(local));
  EXPECT_EQ(normalized_report(dir), normalized_report(local));
  for (const auto& e : fs::directory_iterator(local + "/tables")) {
    const std::string t = e.path().filename().string();
    EXPECT_EQ(without_wall(erts_test::slurp(dir + "/tables/" + t)), without_wall(erts_test::slurp(e.path())))
        << t;
  }
  // Three array tasks, three shards; no store uses WAL, none has a -wal or -shm file.
  std::size_t shards = 0;
  for (const auto& [store, mode] : journal_modes(dir)) {
    EXPECT_EQ(mode, "delete") << store;
    shards += store.rfind("shards/", 0) == 0;
  }
  EXPECT_EQ(shards, 3u);
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string n = e.path().string();
    EXPECT_FALSE(n.ends_with("-wal") || n.ends_with("-shm")) << n;
  }

  auto st = erts_test::run_erts("status " + q(dir));
  ASSERT_EQ(st.rc, 0) << st.err;
  EXPECT_EQ(status_count(st.out, "done"), 6) << st.out;
  EXPECT_EQ(status_count(st.out, "not started"), 0) << st.out;
  EXPECT_EQ(status_count(st.out, "failed"), 0) << st.out;

  // All done: a rerun submits nothing. Merging again changes nothing (idempotent).
  erts_test::ProcessOut again;
  submit(dir, "--trials-per-task 2", &again);
  EXPECT_EQ(again.out, "submitted nothing\n") << again.err;
  EXPECT_FALSE(fs::exists(dir + "/slurm/2"));
  auto m = erts_test::run_erts("merge " + q(dir));
  EXPECT_EQ(m.rc, 0) << m.err;
  EXPECT_EQ(erts_test::digests(dir), erts_test::digests(local));
  EXPECT_EQ(erts_test::stored_rows(dir), 6u);

  // Two shards disagreeing on a trial's digest: an error naming both, nothing merged.
  const std::string bad = erts_test::fresh_dir("slurm_conflict");
  fs::copy(dir, bad, fs::copy_options::recursive);
  fs::remove(bad + "/results.sqlite");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(bad + "/shards"))
    if (e.path().extension() == ".sqlite") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  ASSERT_FALSE(files.empty());
  const fs::path copy = bad + "/shards/zz_copy.sqlite";
  fs::copy_file(files[0], copy);
  erts_test::sql(copy, "UPDATE trials SET digest = '0000000000000000' WHERE rowid = 1");
  auto c = erts_test::run_erts("merge " + q(bad));
  EXPECT_EQ(c.rc, 1) << c.err;
  EXPECT_NE(c.err.find("shards/" + files[0].filename().string()), std::string::npos) << c.err;
  EXPECT_NE(c.err.find("shards/zz_copy.sqlite"), std::string::npos) << c.err;
  EXPECT_FALSE(fs::exists(bad + "/results.sqlite"));
  fs::remove_all(bad);
  fs::remove_all(dir);
  fs::remove_all(local);
}

TEST_F(SlurmBackend, CancelledTaskIsResumedByRerunNothingLostNothingTwice) {
  const std::string dir = erts_test::fresh_dir("slurm_cancel");
  // 6 trials of 6,000 steps in one task, one after another: cancelled after its first stored
  // trial. The same trials run locally give the digests to compare with.
  const std::string args = "--set budget.env_steps=6000 --trials-per-task 6";
  const std::string local = erts_test::fresh_dir("slurm_cancel_local");
  auto l = erts_test::run_erts("run " + q(kManifest) + " --out " + q(local) +
                               " --set budget.env_steps=6000 --jobs 2");
  ASSERT_EQ(l.rc, 0) << l.err;
  erts_test::ProcessOut sub;
  submit(dir, args, &sub);
  const std::string array = job_of(sub, "array_job"), merge = job_of(sub, "merge_job");
  ASSERT_FALSE(array.empty()) << sub.err;

  // While the array is queued or running, a rerun must not submit its trials again.
  erts_test::ProcessOut during;
  submit(dir, args, &during);
  EXPECT_EQ(during.out, "submitted nothing\n") << during.err;
  EXPECT_NE(during.err.find("queued or running in job(s) " + array), std::string::npos) << during.err;

  const auto give_up = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  for (;;) {
    auto st = erts_test::run_erts("status " + q(dir));
    if (status_count(st.out, "done") >= 1) break;
    ASSERT_LT(std::chrono::steady_clock::now(), give_up) << st.out << st.err;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  ASSERT_EQ(sh("scancel " + array).rc, 0);
  wait_for({array, merge});

  auto st = erts_test::run_erts("status " + q(dir));
  const int done_before = status_count(st.out, "done");
  ASSERT_GE(done_before, 1) << st.out;
  std::cerr << "cancelled with " << done_before << " of 6 trials stored\n";
  if (done_before == 6) GTEST_SKIP() << "the task finished all 6 trials before scancel reached it";

  erts_test::ProcessOut rerun;
  submit(dir, args, &rerun);
  const std::string array2 = job_of(rerun, "array_job"), merge2 = job_of(rerun, "merge_job");
  ASSERT_FALSE(array2.empty()) << rerun.err;
  EXPECT_NE(rerun.err.find("for " + std::to_string(6 - done_before) + " trial(s)"), std::string::npos)
      << rerun.err;
  wait_for({array2, merge2});

  auto after = erts_test::run_erts("status " + q(dir));
  EXPECT_EQ(status_count(after.out, "done"), 6) << after.out;
  // Nothing lost, nothing run twice: every trial done in exactly one shard.
  const auto n = done_in_shards(dir);
  EXPECT_EQ(n.size(), 6u) << task_logs(dir);
  for (const auto& [id, k] : n) EXPECT_EQ(k, 1) << id << " is done in " << k << " shards";
  EXPECT_EQ(erts_test::stored_rows(dir), 6u);
  EXPECT_EQ(erts_test::digests(dir), erts_test::digests(local)) << task_logs(dir);
  fs::remove_all(local);
  fs::remove_all(dir);
}

TEST_F(SlurmBackend, RerunWhileTheArrayRunsSubmitsOnlyWhatNoTaskWillRun) {
  const std::string dir = erts_test::fresh_dir("slurm_partial");
  // Six one-trial tasks on a two-CPU node: the last is still pending when it is cancelled.
  erts_test::ProcessOut sub;
  submit(dir, "", &sub);
  const std::string array = job_of(sub, "array_job"), merge = job_of(sub, "merge_job");
  ASSERT_FALSE(array.empty()) << sub.err;
  ASSERT_EQ(sh("scancel " + array + "_5").rc, 0);

  // The rerun submits the cancelled task's trial only (tasks 0-4 are queued, running or done),
  // and its merge job waits for both arrays.
  erts_test::ProcessOut rerun;
  submit(dir, "", &rerun);
  const std::string array2 = job_of(rerun, "array_job"), merge2 = job_of(rerun, "merge_job");
  ASSERT_FALSE(array2.empty()) << rerun.out << rerun.err;
  EXPECT_NE(rerun.err.find("1 array task(s) for 1 trial(s)"), std::string::npos) << rerun.err;
  EXPECT_NE(rerun.err.find("(after " + array2 + ":" + array + ")"), std::string::npos) << rerun.err;
  wait_for({array, merge, array2, merge2});

  const auto n = done_in_shards(dir);
  EXPECT_EQ(n.size(), 6u) << task_logs(dir);
  for (const auto& [id, k] : n) EXPECT_EQ(k, 1) << id << " is done in " << k << " shards";
  const auto golden = nlohmann::json::parse(erts_test::slurp(std::string(ERTS_SOURCE_DIR) +
                                                             "/tests/golden/smoke_digests.json"))
                          .at("trials")
                          .get<std::map<std::string, std::string>>();
  EXPECT_EQ(erts_test::digests(dir), golden);
  fs::remove_all(dir);
}
