// The Slurm backend's parts that need no Slurm (tests/slurm runs the whole path on a real one):
// the manifest's slurm: block changes no id or hash; the new flags' bad input; a --dry-run
// submission whose tasks are run by hand (`erts slurm-task`, as array.sh would) and merged by
// hand (`erts merge`, idempotent, the smoke goldens); merge refusing conflicting digests, a mix
// of manifests and a mix of builds; the mkdir lock (study/shared_lock.hpp); readers (a task,
// a rerun, status, merge) meeting a shard another task is still creating.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "core/error.hpp"
#include "study/manifest.hpp"
#include "study/shared_lock.hpp"
#include "tests/common/erts_process.hpp"

namespace fs = std::filesystem;
using erts_test::q;
using erts_test::sql;

namespace {

const std::string kSmoke = std::string(ERTS_SOURCE_DIR) + "/manifests/smoke.yaml";

std::map<std::string, std::string> goldens() {
  return nlohmann::json::parse(
             erts_test::slurp(std::string(ERTS_SOURCE_DIR) + "/tests/golden/smoke_digests.json"))
      .at("trials")
      .get<std::map<std::string, std::string>>();
}

std::vector<fs::path> shards(const std::string& dir) {
  std::vector<fs::path> v;
  for (const auto& e : fs::directory_iterator(dir + "/shards"))
    if (e.path().extension() == ".sqlite") v.push_back(e.path());
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace

TEST(SlurmLocal, ManifestSlurmBlockChangesNoIdOrHash) {
  const std::string dir = erts_test::fresh_dir("slurm_manifest");
  fs::create_directories(dir);
  std::string text = erts_test::slurp(kSmoke);
  text = std::regex_replace(text, std::regex("include: \\[defaults/dqn.yaml\\]"),
                            "include: [" + std::string(ERTS_SOURCE_DIR) + "/manifests/defaults/dqn.yaml]");
  const std::string plain = dir + "/plain.yaml", with = dir + "/with.yaml";
  std::ofstream(plain) << text;
  std::ofstream(with) << text << "slurm: {partition: short, time: \"1:00:00\", mem: 2G}\n";
  const auto a = erts::study::load_study(plain), b = erts::study::load_study(with);
  EXPECT_EQ(a.manifest_hash, b.manifest_hash);
  ASSERT_EQ(a.trials().size(), b.trials().size());
  for (std::size_t i = 0; i < a.trials().size(); ++i) EXPECT_EQ(a.trials()[i].id, b.trials()[i].id);
  EXPECT_TRUE(a.slurm.empty());
  EXPECT_EQ(b.slurm.at("partition"), "short");
  EXPECT_EQ(b.slurm.at("time"), "1:00:00");
  // Not a mapping: file:line:col.
  std::ofstream(with) << text << "slurm: short\n";
  try {
    erts::study::load_study(with);
    ADD_FAILURE() << "slurm: short was accepted";
  } catch (const erts::BadInput& e) {
    EXPECT_NE(std::string(e.what()).find("slurm: expected a mapping"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(SlurmLocal, SlurmFlagsAreBadInputWithoutTheBackendAndWriteNothing) {
  const std::string dir = erts_test::fresh_dir("slurm_flags");
  for (const std::string flags : {"--slurm partition=x", "--trials-per-task 2", "--dry-run",
                                  "--backend slurm --slurm array=0-3", "--backend slurm --slurm novalue",
                                  "--backend cloud", "--backend slurm --trials-per-task 0"}) {
    auto o = erts_test::run_erts("run " + q(kSmoke) + " --out " + q(dir) + " " + flags);
    EXPECT_EQ(o.rc, 2) << flags << ": " << o.err;
    EXPECT_FALSE(fs::exists(dir)) << flags;
  }
  auto m = erts_test::run_erts("merge " + q(dir));
  EXPECT_EQ(m.rc, 2) << m.err;
  auto s = erts_test::run_erts("status " + q(dir));
  EXPECT_EQ(s.rc, 2) << s.err;
}

TEST(SlurmLocal, DryRunTasksByHandMergeByHandIdempotentAndChecked) {
  const std::string dir = erts_test::fresh_dir("slurm_hand");
  auto d = erts_test::run_erts("run " + q(kSmoke) + " --out " + q(dir) +
                               " --backend slurm --dry-run --trials-per-task 4");
  ASSERT_EQ(d.rc, 0) << d.err;
  EXPECT_NE(erts_test::slurp(dir + "/slurm/1/array.sh").find("#SBATCH --array=0-1"), std::string::npos);
  for (int t : {0, 1}) {
    auto o = erts_test::run_erts("slurm-task " + q(dir) + " --submission 1 --task " + std::to_string(t));
    ASSERT_EQ(o.rc, 0) << o.err;
  }
  // A task run twice runs nothing twice.
  auto again = erts_test::run_erts("slurm-task " + q(dir) + " --submission 1 --task 0");
  EXPECT_EQ(again.rc, 0) << again.err;
  EXPECT_NE(again.err.find("0 trial(s) run"), std::string::npos) << again.err;
  ASSERT_EQ(shards(dir).size(), 2u);

  auto m = erts_test::run_erts("merge " + q(dir));
  ASSERT_EQ(m.rc, 0) << m.err;
  EXPECT_TRUE(fs::exists(dir + "/report.md"));
  EXPECT_EQ(erts_test::digests(dir), goldens());
  auto m2 = erts_test::run_erts("merge " + q(dir));
  ASSERT_EQ(m2.rc, 0) << m2.err;
  EXPECT_NE(m2.err.find("0 trial(s) new"), std::string::npos) << m2.err;
  EXPECT_EQ(erts_test::digests(dir), goldens());
  EXPECT_EQ(erts_test::stored_rows(dir), 6u);
  auto r = erts_test::run_erts("report " + q(dir));
  EXPECT_EQ(r.rc, 0) << r.err;
  auto st = erts_test::run_erts("status " + q(dir));
  EXPECT_EQ(st.rc, 0) << st.err;
  EXPECT_NE(st.out.find("  done         6\n"), std::string::npos) << st.out;
  EXPECT_NE(st.out.find("not submitted (dry run)"), std::string::npos) << st.out;
  // A rerun of the same command now submits nothing.
  auto rerun = erts_test::run_erts("run " + q(kSmoke) + " --out " + q(dir) + " --backend slurm --dry-run");
  EXPECT_EQ(rerun.rc, 0) << rerun.err;
  EXPECT_EQ(rerun.out, "submitted nothing\n") << rerun.err;
  // No store uses WAL; the locks are gone.
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string n = e.path().string();
    EXPECT_FALSE(n.ends_with("-wal") || n.ends_with("-shm") || n.ends_with(".owner") ||
                 n.ends_with(".lock"))
        << n;
  }

  const auto s = shards(dir);
  auto fresh_copy = [&](const std::string& tag) {
    const std::string c = erts_test::fresh_dir("slurm_hand_" + tag);
    fs::copy(dir, c, fs::copy_options::recursive);
    fs::remove(c + "/results.sqlite");
    return c;
  };
  {  // The same trial with two digests: exit 1, both shards named, nothing written.
    const std::string c = fresh_copy("conflict");
    fs::copy_file(s[0], c + "/shards/x_9.sqlite");
    sql(c + "/shards/x_9.sqlite", "UPDATE trials SET digest = '0123456789abcdef' WHERE rowid = 1");
    auto o = erts_test::run_erts("merge " + q(c));
    EXPECT_EQ(o.rc, 1) << o.err;
    EXPECT_NE(o.err.find("shards/" + s[0].filename().string()), std::string::npos) << o.err;
    EXPECT_NE(o.err.find("shards/x_9.sqlite"), std::string::npos) << o.err;
    EXPECT_FALSE(fs::exists(c + "/results.sqlite"));
    fs::remove_all(c);
  }
  {  // Another build (other code): refused, naming the shards of each.
    const std::string c = fresh_copy("build");
    sql(c + "/shards/" + s[1].filename().string(),
        "UPDATE runs SET provenance = json_set(provenance, '$.code_tree', 'another')");
    auto o = erts_test::run_erts("merge " + q(c));
    EXPECT_EQ(o.rc, 1) << o.err;
    EXPECT_NE(o.err.find("different builds"), std::string::npos) << o.err;
    EXPECT_FALSE(fs::exists(c + "/results.sqlite"));
    fs::remove_all(c);
  }
  {  // A writer that died mid-transaction (a node failure) left its lock and SQLite's dotfile
     // lock behind: readers clear both once the owner is known to be gone, instead of waiting.
    const std::string c = fresh_copy("stale");
    const pid_t child = ::fork();
    if (child == 0) ::_exit(0);
    int st = 0;
    ::waitpid(child, &st, 0);
    char host[256] = {};
    ::gethostname(host, sizeof host - 1);
    const std::string db = c + "/shards/" + s[0].filename().string();
    fs::create_directories(db + ".owner");
    std::ofstream(db + ".owner/owner") << "host=" << host << " pid=" << child << " job= since=x\n";
    fs::create_directories(db + ".lock");
    auto o = erts_test::run_erts("merge " + q(c));
    EXPECT_EQ(o.rc, 0) << o.err;
    EXPECT_FALSE(fs::exists(db + ".lock"));
    EXPECT_EQ(erts_test::digests(c), goldens());
    fs::remove_all(c);
  }
  {  // Another manifest: refused.
    const std::string c = fresh_copy("manifest");
    sql(c + "/shards/" + s[1].filename().string(),
        "UPDATE meta SET value = 'feedfacefeedface' WHERE key = 'manifest_hash'");
    auto o = erts_test::run_erts("merge " + q(c));
    EXPECT_EQ(o.rc, 1) << o.err;
    EXPECT_NE(o.err.find("different manifests"), std::string::npos) << o.err;
    fs::remove_all(c);
  }
  fs::remove_all(dir);
}

TEST(SlurmLocal, SharedLockRefusesALiveOwnerAndTakesOverADeadOne) {
  const std::string dir = erts_test::fresh_dir("slurm_lock");
  fs::create_directories(dir);
  const std::string path = dir + "/x.owner";
  {
    erts::study::SharedLock a(path, "x");
    EXPECT_TRUE(fs::is_directory(path));
    EXPECT_NE(erts_test::slurp(path + "/owner").find("pid=" + std::to_string(::getpid())), std::string::npos);
    try {
      erts::study::SharedLock b(path, "x");
      ADD_FAILURE() << "a live owner's lock was taken";
    } catch (const erts::BadInput& e) {
      EXPECT_NE(std::string(e.what()).find("locked by host="), std::string::npos) << e.what();
    }
  }
  EXPECT_FALSE(fs::exists(path));  // released

  // A dead process's lock on this host is stale.
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int st = 0;
  ::waitpid(child, &st, 0);
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  fs::create_directories(path);
  std::ofstream(path + "/owner") << "host=" << host << " pid=" << child << " job= since=x\n";
  {
    erts::study::SharedLock c(path, "x");
    EXPECT_TRUE(c.took_over());
  }
  // Another host's, outside Slurm: cannot be checked, refused with the path to remove.
  fs::create_directories(path);
  std::ofstream(path + "/owner") << "host=elsewhere-node pid=1 job= since=x\n";
  try {
    erts::study::SharedLock d(path, "x");
    ADD_FAILURE() << "another host's lock was taken";
  } catch (const erts::BadInput& e) {
    EXPECT_NE(std::string(e.what()).find("remove " + path), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

// Another task's shard as a starting task leaves it for a moment: the empty file SQLite's open
// creates, then the tables with no study recorded yet. Every reader of the folder lists the
// shards (a task skips trials done elsewhere, a rerun, status, merge): none may fail on it.
// A task that started beside another once lost its trials to this ("no such table: meta").
TEST(SlurmLocal, AShardItsTaskIsStillCreatingStopsNoReader) {
  const std::string dir = erts_test::fresh_dir("slurm_starting");
  auto d = erts_test::run_erts("run " + q(kSmoke) + " --out " + q(dir) +
                               " --backend slurm --dry-run --trials-per-task 4");
  ASSERT_EQ(d.rc, 0) << d.err;
  fs::create_directories(dir + "/shards");
  std::ofstream(dir + "/shards/1000_0.sqlite").flush();  // 0 bytes: opened, nothing written yet
  ASSERT_EQ(fs::file_size(dir + "/shards/1000_0.sqlite"), 0u);
  auto t0 = erts_test::run_erts("slurm-task " + q(dir) + " --submission 1 --task 0");
  ASSERT_EQ(t0.rc, 0) << t0.err;
  // Tables and no study yet: a copy of task 0's shard, emptied.
  const auto s = shards(dir);
  ASSERT_EQ(s.size(), 2u);
  fs::copy_file(s[1], dir + "/shards/1000_1.sqlite");
  sql(dir + "/shards/1000_1.sqlite", "DELETE FROM meta; DELETE FROM runs; DELETE FROM trials;");
  auto t1 = erts_test::run_erts("slurm-task " + q(dir) + " --submission 1 --task 1");
  ASSERT_EQ(t1.rc, 0) << t1.err;

  auto st = erts_test::run_erts("status " + q(dir));
  EXPECT_EQ(st.rc, 0) << st.err;
  EXPECT_NE(st.out.find("  done         6\n"), std::string::npos) << st.out;
  auto rerun = erts_test::run_erts("run " + q(kSmoke) + " --out " + q(dir) + " --backend slurm --dry-run");
  EXPECT_EQ(rerun.rc, 0) << rerun.err;
  EXPECT_EQ(rerun.out, "submitted nothing\n") << rerun.err;
  auto m = erts_test::run_erts("merge " + q(dir));
  ASSERT_EQ(m.rc, 0) << m.err;
  EXPECT_EQ(erts_test::digests(dir), goldens());
  EXPECT_EQ(erts_test::stored_rows(dir), 6u);
  // A shard that is not a store at all is an error naming it (SQLite's message alone names
  // no file), and merge writes nothing.
  std::ofstream(dir + "/shards/zz_9.sqlite") << "not a database, and longer than SQLite's header\n";
  auto bad = erts_test::run_erts("merge " + q(dir));
  EXPECT_EQ(bad.rc, 2) << bad.err;
  EXPECT_NE(bad.err.find("shards/zz_9.sqlite: cannot read the store"), std::string::npos) << bad.err;
  EXPECT_EQ(erts_test::stored_rows(dir), 6u);
  fs::remove_all(dir);
}

// `erts status` on a local run's folder: its store is WAL, which the shards' unix-dotfile VFS
// cannot open ("unable to open database file"), so it is read as the
// folder says; finished, and while a writer holds it open (a run in progress).
TEST(SlurmLocal, StatusReadsALocalRunsStoreFinishedAndWhileItIsWritten) {
  const std::string dir = erts_test::fresh_dir("status_local");
  auto r = erts_test::run_erts("run " + q(kSmoke) + " --out " + q(dir) + " --jobs 2");
  ASSERT_EQ(r.rc, 0) << r.err;
  auto st = erts_test::run_erts("status " + q(dir));
  EXPECT_EQ(st.rc, 0) << st.err;
  EXPECT_NE(st.out.find("  done         6\n"), std::string::npos) << st.out;
  EXPECT_NE(st.out.find("a local run"), std::string::npos) << st.out;

  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dir + "/results.sqlite").c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "BEGIN IMMEDIATE; UPDATE meta SET value = value WHERE key = 'study';",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  ASSERT_TRUE(fs::exists(dir + "/results.sqlite-wal"));
  auto during = erts_test::run_erts("status " + q(dir));
  EXPECT_EQ(during.rc, 0) << during.err;
  EXPECT_NE(during.out.find("  done         6\n"), std::string::npos) << during.out;
  sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
  sqlite3_close(db);
  fs::remove_all(dir);
}
