// The result store: one SQLite database per study directory, `<dir>/results.sqlite` (WAL; on
// a shared filesystem, see StoreFile, a rollback journal).
//
// Schema (schema_version 1; every JSON column is UTF-8 text):
//   meta(key TEXT PRIMARY KEY, value TEXT)
//       schema_version, study, title, manifest_path, manifest_text, manifest_hash,
//       eval (JSON {every, episodes, greedy}), seeds (JSON list), cells (JSON list of labels
//       in design order), metrics (JSON), report (JSON)
//   runs(run_id INTEGER PRIMARY KEY, started_at TEXT, finished_at TEXT, jobs INTEGER,
//        argv TEXT, provenance TEXT)       one row per `erts run` invocation; provenance is a
//                                          JSON object (git commit, compiler, flags, versions)
//   trials(trial_id TEXT PRIMARY KEY, ord INTEGER, cell_id TEXT, cell TEXT, factors TEXT,
//          seed INTEGER, status TEXT, error TEXT, digest TEXT, wall_s REAL,
//          env_steps INTEGER, config TEXT, run_id INTEGER, finished_at TEXT)
//       one row per finished trial (status "done" or "failed"); ord = index in the design's
//       trial order (cell-major); seed is stored as the two's-complement int64 of the uint64
//   curves(trial_id TEXT, name TEXT, n INTEGER, x BLOB, y BLOB, PRIMARY KEY(trial_id, name))
//       one row per logged curve; x and y are n little-endian IEEE-754 float64 values, so
//       every number round-trips bit for bit (NaN and Inf included)
//   params(trial_id TEXT PRIMARY KEY, n INTEGER, data BLOB)
//       the agent's final parameters (n float64 values, as the curves): with the curves, all
//       that the digest covers, so that the stored digest can be recomputed from the store
//       (check_stored_digest). Stores written before this table existed have no rows in it.
// Per-trial metrics are not stored: reports compute them from the curves.
//
// Rules:
// - Each finished trial is written in one transaction, so a kill loses only trials in flight.
// - A writer holds an exclusive flock on `<dir>/erts.lock` for its whole life; a second writer
//   is refused with BadInput (exit 2) naming the holder's pid. A store on a shared filesystem
//   (StoreFile::shared) is locked by a mkdir'd directory instead (study/shared_lock.hpp).
// - Re-running a manifest into the same directory skips trials with status "done" and
//   re-runs "failed" ones (their row is replaced).
// - A manifest whose hash differs from the stored one is accepted only as a superset: every
//   stored trial id must be a trial of the new study, and the evaluation protocol must be the
//   same (more seeds or more variants extend a study; anything else is refused with exit 2).
//   The stored manifest (text, hash, cells, seeds) is then replaced by the new one.
#pragma once
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/results.hpp"
#include "study/shared_lock.hpp"
#include "study/study_spec.hpp"

struct sqlite3;

namespace erts::study {

// Where and how this binary was built and run: git commit, compiler, flags, library versions.
std::map<std::string, std::string> collect_provenance();

// The keys of a run's provenance (its JSON text) that say which build computed it, not where it
// ran: host and nn_kernels may differ between machines without changing a bit
// (docs/architecture.md). The library versions are those loaded where it ran
// (study/library_versions.hpp), so machines with different shared libraries (a cluster's nodes)
// are different builds. Two runs with equal build provenance compute equal trials. The
// code_tree (study/build_info.hpp) stands for the commit where it is known.
nlohmann::json build_provenance(const std::string& prov_text);

// Which database file of a study folder, and how it is opened. Local (the default): WAL and an
// flock on <dir>/erts.lock. Shared (a folder on a filesystem a cluster's nodes share: --backend
// slurm; the default when <dir>/slurm/ exists): no WAL anywhere (SQLite: "WAL does not work
// over a network filesystem"), a rollback journal (journal_mode=DELETE, synchronous=FULL);
// SQLite's own locks through its "unix-dotfile" VFS (a <db>.lock directory, mkdir(2)) rather
// than fcntl; the writer's lock a SharedLock on <db>.owner (owner host, pid, Slurm job).
struct StoreFile {
  std::string db;               // the database; empty: <dir>/results.sqlite
  std::optional<bool> shared;   // empty: is_shared_folder(dir)
};
bool is_shared_folder(const std::string& dir);  // <dir>/slurm/ exists

// A trial row without its curves (status, shard checks).
struct TrialRow {
  std::string trial_id, cell, status, digest, finished_at;
  std::uint64_t seed = 0;
  std::int64_t ord = 0;
};
// A row of the runs table.
struct RunRow {
  std::int64_t run_id = 0, jobs = 0;
  std::string started_at, finished_at, argv, provenance;
};

class Store {
 public:
  enum class Mode { read, write };
  // write: creates `dir` and the database if needed and takes the directory lock (BadInput if
  // another process holds it, or if the store cannot be written: read-only, disk full).
  // read: the database must exist (BadInput otherwise); no lock, opened read-only (a store on
  // a read-only file system or without write permission is read as immutable).
  Store(const std::string& dir, Mode mode, const StoreFile& file = {});
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  // Checks that `spec` may be run into this store (see the rules above; BadInput if not) and
  // records its manifest. Returns the ids of the trials already done (to be skipped).
  std::set<std::string> begin_study(const StudySpec& spec);
  // A new row of `runs`; returns its id.
  std::int64_t begin_run(int jobs, const std::string& argv);
  void end_run(std::int64_t run_id);
  // One finished trial, with its curves, in one transaction (replaces an earlier failed row).
  void put_trial(const TrialResult& r, std::int64_t ord, std::int64_t run_id);

  // The stored evaluation protocol (for verify), and everything stored. A store that cannot be
  // read (a corrupt file, a database erts did not write: SQLite or JSON errors) is a BadInput
  // naming the file.
  EvalSpec eval() const;
  StudyResults load() const;

  // Overwrite a stored digest (tests use it to check that verify catches a changed digest).
  void set_digest(const std::string& trial_id, const std::string& digest);

  // In a forked worker: drop the lock descriptor without touching SQLite, so that the lock
  // dies with the parent (a child must never use the parent's database connection).
  void forget_in_child();

  const std::string& dir() const { return dir_; }
  const std::string& db_path() const { return db_path_; }

  // For erts merge (study/slurm.hpp): rows without curves, the meta table, the runs table.
  std::vector<TrialRow> trial_rows() const;
  std::map<std::string, std::string> all_meta() const;
  std::vector<RunRow> runs() const;
  // Whether the tables exist: false for the empty file a writer's open has just created and
  // whose schema it has not yet committed (a reader listing the shards can meet one).
  bool has_schema() const;
  // Replaces the meta table by `meta` (a shard's), in one transaction.
  void set_all_meta(const std::map<std::string, std::string>& meta);
  // Copies run `r` of shard `shard` into this store once (idempotent); returns its run id here.
  std::int64_t import_run(const std::string& shard, const RunRow& r);

 private:
  // Closes the connection, the flock and the shared lock (a failing constructor's cleanup).
  void release();
  void exec(const char* sql) const;
  EvalSpec eval_rows() const;
  StudyResults load_rows() const;
  [[noreturn]] void unreadable(const std::exception& e) const;
  // A write that failed (disk full, read-only file or folder, I/O error): rolls back what is
  // open and throws BadInput naming the condition and the store's path; the trials committed
  // before are kept.
  [[noreturn]] void write_failed(const std::string& what, const std::exception& e);
  std::optional<std::string> meta(const std::string& key) const;
  void set_meta(const std::string& key, const std::string& value) const;

  std::string dir_, db_path_;
  bool shared_ = false;
  sqlite3* db_ = nullptr;
  int lock_fd_ = -1;
  std::unique_ptr<SharedLock> shared_lock_;
};

// Everything the reports need, from the store alone (read-only; works during a run).
StudyResults load_results(const std::string& dir);

// The digest of a stored trial recomputed from its stored curves and parameters: empty when it
// matches the stored digest, otherwise what differs ("<cell> seed S (<trial id>): stored X,
// curves and parameters give Y"). A trial without stored parameters (an older store) is not
// checked: nullopt. This catches corruption and edits of the store; FNV-1a is not a
// cryptographic hash, so it does not resist a deliberate forgery.
std::optional<std::string> check_stored_digest(const TrialResult& t);

// Every trial of `r` whose stored digest does not match its stored curves and parameters (in
// design order), and how many trials could not be checked (no stored parameters).
struct DigestCheck {
  std::vector<std::string> mismatches;
  std::size_t unchecked = 0;
};
DigestCheck check_stored_digests(const StudyResults& r);

}  // namespace erts::study
