#include "study/store.hpp"

#include "components/nn/kernels.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/statvfs.h>
#include <signal.h>
#include <unistd.h>

#include <array>
#include <bit>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <stdexcept>
#include <thread>

#include "core/error.hpp"
#include "core/fault.hpp"
#include "core/files.hpp"
#include "core/params.hpp"
#include "study/build_info.hpp"
#include "study/library_versions.hpp"

namespace erts::study {
namespace fs = std::filesystem;

namespace {

constexpr const char* kSchemaVersion = "1";
constexpr const char* kDbName = "results.sqlite";
constexpr const char* kLockName = "erts.lock";

// The OS error (errno) behind the last failed SQLite call, taken at the failure: finalising a
// statement or rolling back afterwards resets SQLite's own record of it.
int g_last_sys_errno = 0;
int g_last_code = 0;

struct Stmt {
  sqlite3_stmt* s = nullptr;
  Stmt(sqlite3* db, const char* sql) {
    if (sqlite3_prepare_v2(db, sql, -1, &s, nullptr) != SQLITE_OK)
      throw std::runtime_error(std::string("sqlite: ") + sqlite3_errmsg(db) + " in: " + sql);
  }
  ~Stmt() { sqlite3_finalize(s); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  Stmt& text(int i, const std::string& v) {
    sqlite3_bind_text(s, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Stmt& i64(int i, std::int64_t v) {
    sqlite3_bind_int64(s, i, v);
    return *this;
  }
  Stmt& real(int i, double v) {
    sqlite3_bind_double(s, i, v);
    return *this;
  }
  Stmt& blob(int i, const std::vector<double>& v) {
    sqlite3_bind_blob(s, i, v.data(), static_cast<int>(v.size() * sizeof(double)),
                      SQLITE_TRANSIENT);
    return *this;
  }
  bool step() {
    int rc = sqlite3_step(s);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    g_last_sys_errno = sqlite3_system_errno(sqlite3_db_handle(s));
    g_last_code = rc;
    throw std::runtime_error(std::string("sqlite: ") + sqlite3_errmsg(sqlite3_db_handle(s)));
  }
  std::string col_text(int i) const {
    const unsigned char* p = sqlite3_column_text(s, i);
    return p ? std::string(reinterpret_cast<const char*>(p),
                           static_cast<std::size_t>(sqlite3_column_bytes(s, i)))
             : std::string();
  }
  std::int64_t col_i64(int i) const { return sqlite3_column_int64(s, i); }
  double col_real(int i) const { return sqlite3_column_double(s, i); }
  std::vector<double> col_doubles(int i) const {
    const void* p = sqlite3_column_blob(s, i);
    auto n = static_cast<std::size_t>(sqlite3_column_bytes(s, i)) / sizeof(double);
    std::vector<double> v(n);
    if (n) std::memcpy(v.data(), p, n * sizeof(double));
    return v;
  }
};

static_assert(sizeof(double) == 8 && std::endian::native == std::endian::little,
              "curves are stored as little-endian float64");

nlohmann::json eval_json(const EvalSpec& e) {
  return {{"every", e.every}, {"episodes", e.episodes}, {"greedy", e.greedy}};
}

}  // namespace

nlohmann::json build_provenance(const std::string& prov_text) {
  const nlohmann::json p = nlohmann::json::parse(prov_text.empty() ? "{}" : prov_text);
  nlohmann::json b = nlohmann::json::object();
  for (const char* k : {"git_commit", "code_tree", "git_dirty", "compiler", "cplusplus", "flags"})
    if (p.contains(k)) b[k] = p[k];
  for (const LibraryVersion& l : library_version_readers())
    if (p.contains(l.name)) b[l.name] = p[l.name];
  // The code, not the commit, makes the build (a docs-only commit changes nothing); stores
  // written before code_tree was recorded are compared by commit.
  if (b.contains("code_tree") && b["code_tree"] != "unknown") b.erase("git_commit");
  return b;
}

std::map<std::string, std::string> collect_provenance() {
  std::map<std::string, std::string> p;
  // The checkout this binary was compiled from, fixed at build time (study/build_info.hpp).
  p["git_commit"] = kBuildGitCommit;
  if (p["git_commit"] != "unknown") {
    p["code_tree"] = kBuildCodeTree;
    p["git_dirty"] = kBuildGitDirty ? "true" : "false";
  }
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) p["executable"] = exe.string();
  p["compiler"] = std::string("g++ ") + __VERSION__;
  p["cplusplus"] = std::to_string(__cplusplus);
  std::string flags;
#ifdef __OPTIMIZE__
  flags += "optimize ";
#endif
#ifdef NDEBUG
  flags += "NDEBUG ";
#endif
#ifdef __FAST_MATH__
  flags += "fast-math ";
#endif
#ifdef __AVX2__
  flags += "avx2 ";
#elif defined(__AVX__)
  flags += "avx ";
#elif defined(__SSE2__)
  flags += "sse2 ";
#endif
#ifdef __FMA__
  flags += "fma ";
#endif
#ifdef __SANITIZE_ADDRESS__
  flags += "asan ";
#endif
  if (!flags.empty()) flags.pop_back();
  p["flags"] = flags;
  // The instruction set nn's kernels dispatched to; results are the same bits on every one
  // (components/nn/kernels.hpp), so this is for the speed figures, not for reproducibility.
  p["nn_kernels"] = std::string(nn::kernel::isa_name(nn::kernel::active_isa()));
  for (const auto& [name, version] : library_versions()) p[name] = version;
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) == 0) p["host"] = host;
  return p;
}

bool is_shared_folder(const std::string& dir) {
  std::error_code ec;
  return fs::is_directory(fs::path(dir) / "slurm", ec);
}

Store::Store(const std::string& dir, Mode mode, const StoreFile& file)
    : dir_(dir),
      db_path_(file.db.empty() ? (fs::path(dir) / kDbName).string() : file.db),
      shared_(file.shared.value_or(is_shared_folder(dir))) {
  const fs::path db_path = db_path_;
  // SQLite's unix-dotfile VFS locks with a <db>.lock directory; one left by a writer that died
  // mid-transaction (a node failure) would lock the store for good. Removed once that
  // writer's own lock is known to be stale, or at once when nobody holds it and it is older
  // than a minute (a reader holds it for milliseconds).
  auto clear_dotlock = [&](bool owner_stale) {
    const fs::path dot = db_path_ + ".lock";
    std::error_code ec;
    if (!fs::is_directory(dot, ec)) return;
    auto age = fs::file_time_type::clock::now() - fs::last_write_time(dot, ec);
    if (!ec && (owner_stale || age > std::chrono::minutes(1))) fs::remove_all(dot, ec);
  };
  if (mode == Mode::read) {
    if (!fs::exists(db_path)) throw BadInput(dir + ": no results store (" + db_path.string() + ")");
    if (shared_) {
      const auto o = SharedLock::owner(db_path_ + ".owner");
      clear_dotlock(o && o->stale);
      if (!o) clear_dotlock(false);
    }
  } else if (shared_) {
    std::error_code ec;
    fs::create_directories(db_path.parent_path().empty() ? fs::path(".") : db_path.parent_path(), ec);
    if (ec) throw BadInput(dir + ": cannot create the output directory: " + ec.message());
    shared_lock_ = std::make_unique<SharedLock>(db_path_ + ".owner", db_path_);
    clear_dotlock(shared_lock_->took_over());
  } else {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw BadInput(dir + ": cannot create the output directory: " + ec.message());
    fs::path lock_path = fs::path(dir) / kLockName;
    lock_fd_ = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (lock_fd_ < 0)
      throw BadInput(lock_path.string() + ": cannot open the lock file: " + std::strerror(errno));
    // A SIGKILLed run's worker can hold the lock for a moment after its parent died: it shares
    // the parent's lock from fork() until it closes its copy (Store::forget_in_child) or dies of
    // PR_SET_PDEATHSIG, and on a loaded machine that takes a while. So when the recorded owner
    // no longer exists, wait up to 5 s for the lock before refusing; a live owner is refused at
    // once.
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
      char buf[32] = {};
      ssize_t n = ::pread(lock_fd_, buf, sizeof buf - 1, 0);
      std::string holder = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "?";
      while (!holder.empty() && holder.back() == '\n') holder.pop_back();
      const auto owner = parse_int(holder);
      const bool owner_gone =
          owner && *owner > 0 && ::kill(static_cast<pid_t>(*owner), 0) != 0 && errno == ESRCH;
      if (owner_gone && std::chrono::steady_clock::now() < give_up) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        continue;
      }
      ::close(lock_fd_);
      lock_fd_ = -1;
      throw BadInput(dir + ": another `erts run` (pid " + holder +
                     ") is writing to this directory; wait for it to finish or choose another "
                     "--out");
    }
    std::string pid = std::to_string(::getpid()) + "\n";
    if (::ftruncate(lock_fd_, 0) != 0 || ::pwrite(lock_fd_, pid.data(), pid.size(), 0) < 0) {
      // The pid is only for the message above; the lock itself holds.
    }
  }
  int flags = mode == Mode::read ? SQLITE_OPEN_READONLY : (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  if (mode == Mode::read && (::access(dir.c_str(), W_OK) != 0 || ::access(db_path.c_str(), W_OK) != 0)) {
    // A WAL reader needs to write the -shm file beside the store; where it cannot, no writer
    // can be running either, so the file is read as immutable.
    std::string uri = "file:";
    for (char ch : fs::absolute(db_path).string()) {
      if (ch == '?' || ch == '#' || ch == '%') {
        char hex[4];
        std::snprintf(hex, sizeof hex, "%%%02X", static_cast<unsigned char>(ch));
        uri += hex;
      } else {
        uri += ch;
      }
    }
    uri += "?immutable=1";
    if (sqlite3_open_v2(uri.c_str(), &db_, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI,
                        shared_ ? "unix-dotfile" : nullptr) == SQLITE_OK)
      return;
    sqlite3_close(db_);
    db_ = nullptr;
  }
  // A shared store is opened read-write by readers too, so that one of them can roll back the
  // hot journal a writer killed mid-transaction left (readers write nothing else).
  if (mode == Mode::read && shared_) flags = SQLITE_OPEN_READWRITE;
  if (sqlite3_open_v2(db_path.c_str(), &db_, flags, shared_ ? "unix-dotfile" : nullptr) !=
      SQLITE_OK) {
    std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    release();
    throw BadInput(db_path.string() + ": " + msg);
  }
  sqlite3_busy_timeout(db_, 10000);
  if (mode == Mode::write) try {
    if (shared_) {
      // No WAL on a shared filesystem; a rollback journal with full syncs.
      exec("PRAGMA journal_mode=DELETE");
      exec("PRAGMA synchronous=FULL");
    } else {
      exec("PRAGMA journal_mode=WAL");
      // WAL + NORMAL survives a killed process (a power loss may lose the last commits).
      exec("PRAGMA synchronous=NORMAL");
    }
    // The schema and its version in one transaction: a reader sees no tables or all of them
    // (has_schema), never a store with a meta table and no trials table.
    exec("BEGIN IMMEDIATE");
    exec(
        "CREATE TABLE IF NOT EXISTS meta(key TEXT PRIMARY KEY, value TEXT);"
        "CREATE TABLE IF NOT EXISTS runs(run_id INTEGER PRIMARY KEY, started_at TEXT,"
        " finished_at TEXT, jobs INTEGER, argv TEXT, provenance TEXT);"
        "CREATE TABLE IF NOT EXISTS trials(trial_id TEXT PRIMARY KEY, ord INTEGER,"
        " cell_id TEXT, cell TEXT, factors TEXT, seed INTEGER, status TEXT, error TEXT,"
        " digest TEXT, wall_s REAL, env_steps INTEGER, config TEXT, run_id INTEGER,"
        " finished_at TEXT);"
        "CREATE TABLE IF NOT EXISTS curves(trial_id TEXT, name TEXT, n INTEGER, x BLOB,"
        " y BLOB, PRIMARY KEY(trial_id, name));"
        "CREATE TABLE IF NOT EXISTS params(trial_id TEXT PRIMARY KEY, n INTEGER, data BLOB);");
    if (shared_)
      exec(
          "CREATE TABLE IF NOT EXISTS merged_runs(shard TEXT, shard_run_id INTEGER,"
          " run_id INTEGER, PRIMARY KEY(shard, shard_run_id));");
    auto v = meta("schema_version");
    if (!v) set_meta("schema_version", kSchemaVersion);
    exec("COMMIT");
    if (v && *v != kSchemaVersion) {
      release();
      throw BadInput(db_path.string() + ": store schema version " + *v + ", this erts writes " +
                     kSchemaVersion);
    }
  } catch (const BadInput&) {
    throw;
  } catch (const std::exception& e) {
    // release() only once write_failed has read the connection's error codes.
    try {
      write_failed("open it for writing", e);
    } catch (...) {
      release();
      throw;
    }
  }
}

// A throwing constructor runs no destructor: it calls this instead (closing the connection
// rolls back an open transaction and releases SQLite's lock).
void Store::release() {
  sqlite3_close(db_);
  db_ = nullptr;
  if (lock_fd_ >= 0) ::close(lock_fd_);
  lock_fd_ = -1;
  shared_lock_.reset();
}

Store::~Store() {
  if (db_) sqlite3_close(db_);
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the flock
}

void Store::forget_in_child() {
  if (lock_fd_ >= 0) ::close(lock_fd_);
  lock_fd_ = -1;
  if (shared_lock_) shared_lock_->forget();
  db_ = nullptr;  // never closed here: the connection belongs to the parent
}

void Store::write_failed(const std::string& what, const std::exception& e) {
  const fs::path db_path = db_path_;
  std::string why = e.what();
  if (db_) {
    const int ext = g_last_code ? g_last_code : sqlite3_extended_errcode(db_);
    const int code = ext & 0xff;
    const int sys = g_last_sys_errno ? g_last_sys_errno : sqlite3_system_errno(db_);
    g_last_code = g_last_sys_errno = 0;
    // SQLite reports a write past RLIMIT_FSIZE (EFBIG) as a plain write I/O error, and its
    // errno record is not reliable by then: look at the limit and the free space instead.
    bool out_of_room = code == SQLITE_FULL || sys == ENOSPC || sys == EFBIG || sys == EDQUOT;
    if (!out_of_room && ext == SQLITE_IOERR_WRITE) {
      rlimit lim{};
      struct statvfs fsinfo{};
      const bool limited = ::getrlimit(RLIMIT_FSIZE, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY;
      const bool nearly_full = ::statvfs(dir_.c_str(), &fsinfo) == 0 &&
                               double(fsinfo.f_bavail) * double(fsinfo.f_frsize) < 16e6;
      out_of_room = limited || nearly_full;
    }
    if (out_of_room)
      why = "the disk is full (or the file size limit is reached)";
    else if (code == SQLITE_READONLY || code == SQLITE_PERM || code == SQLITE_CANTOPEN ||
             sys == EROFS || sys == EACCES)
      why = "the store is read-only (no write permission, or a read-only file system)";
    else if (code == SQLITE_IOERR)
      why = "an I/O error (" + std::string(sqlite3_errmsg(db_)) +
            (sys ? std::string(": ") + std::strerror(sys) : std::string()) + ")";
    // What was open is given up; SQLite may have rolled it back already (SQLITE_FULL does).
    if (!sqlite3_get_autocommit(db_)) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  std::string kept;
  if (db_) {
    sqlite3_stmt* q = nullptr;
    if (sqlite3_prepare_v2(db_, "SELECT count(*) FROM trials", -1, &q, nullptr) == SQLITE_OK &&
        sqlite3_step(q) == SQLITE_ROW)
      kept = "; the " + std::to_string(sqlite3_column_int64(q, 0)) +
             " trial(s) stored before are kept: make room and rerun the same command to resume";
    sqlite3_finalize(q);
  }
  if (db_) {
    sqlite3_close(db_);
    db_ = nullptr;
  }
  if (lock_fd_ >= 0) {
    ::close(lock_fd_);
    lock_fd_ = -1;
  }
  shared_lock_.reset();
  throw BadInput(db_path.string() + ": cannot " + what + ": " + why + kept);
}

void Store::exec(const char* sql) const {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    g_last_sys_errno = sqlite3_system_errno(db_);
    g_last_code = sqlite3_extended_errcode(db_);
    std::string msg = err ? err : "?";
    sqlite3_free(err);
    throw std::runtime_error("sqlite: " + msg + " in: " + sql);
  }
}

std::optional<std::string> Store::meta(const std::string& key) const {
  Stmt q(db_, "SELECT value FROM meta WHERE key = ?");
  q.text(1, key);
  if (q.step()) return q.col_text(0);
  return std::nullopt;
}

void Store::set_meta(const std::string& key, const std::string& value) const {
  Stmt q(db_, "INSERT OR REPLACE INTO meta(key, value) VALUES(?, ?)");
  q.text(1, key).text(2, value);
  q.step();
}

std::set<std::string> Store::begin_study(const StudySpec& spec) {
  std::vector<Trial> trials = spec.trials();
  std::map<std::string, std::int64_t> ord;
  for (std::size_t i = 0; i < trials.size(); ++i)
    ord[trials[i].id] = static_cast<std::int64_t>(i);

  auto stored_hash = meta("manifest_hash");
  if (stored_hash && *stored_hash != spec.manifest_hash) {
    // A changed manifest may only extend the study (more seeds, more cells).
    auto stored_study = meta("study").value_or("");
    if (stored_study != spec.name)
      throw BadInput(dir_ + ": holds study '" + stored_study + "', not '" + spec.name +
                     "'; choose another --out");
    auto stored_eval = nlohmann::json::parse(meta("eval").value_or("{}"));
    if (stored_eval != eval_json(spec.eval))
      throw BadInput(dir_ + ": the manifest changed its evaluation protocol (stored " +
                     stored_eval.dump() + ", now " + eval_json(spec.eval).dump() +
                     "); results would not be comparable: choose another --out");
    Stmt q(db_, "SELECT trial_id, cell, seed FROM trials ORDER BY ord");
    std::size_t missing = 0;
    std::string example;
    while (q.step()) {
      if (!ord.count(q.col_text(0))) {
        if (missing++ == 0)
          example = "'" + q.col_text(1) + "' seed " +
                    std::to_string(static_cast<std::uint64_t>(q.col_i64(2)));
      }
    }
    if (missing)
      throw BadInput(dir_ + ": the manifest changed (stored hash " + *stored_hash + ", now " +
                     spec.manifest_hash + ") and " + std::to_string(missing) +
                     " stored trial(s) are not trials of it (e.g. " + example +
                     "); only extensions (more seeds or cells) may reuse a directory: choose "
                     "another --out");
  }

  exec("BEGIN IMMEDIATE");
  try {
    nlohmann::json cells = nlohmann::json::array();
    for (const auto& c : spec.cells) cells.push_back(c.label);
    set_meta("study", spec.name);
    set_meta("title", spec.title);
    set_meta("manifest_path", spec.manifest_path);
    set_meta("manifest_text", spec.manifest_text);
    set_meta("manifest_hash", spec.manifest_hash);
    set_meta("eval", eval_json(spec.eval).dump());
    set_meta("seeds", nlohmann::json(spec.seeds).dump());
    set_meta("cells", cells.dump());
    set_meta("metrics", spec.metrics.dump());
    set_meta("report", spec.report.dump());
    // An extension renumbers the design order and may relabel cells.
    Stmt up(db_, "UPDATE trials SET ord = ?, cell = ?, factors = ? WHERE trial_id = ?");
    for (const auto& t : trials) {
      up.i64(1, ord[t.id]).text(2, t.cell->label).text(3, nlohmann::json(t.cell->factors).dump());
      up.text(4, t.id);
      up.step();
      sqlite3_reset(up.s);
    }
    exec("COMMIT");
  } catch (const std::exception& e) {
    write_failed("record the manifest", e);
  }

  std::set<std::string> done;
  Stmt q(db_, "SELECT trial_id FROM trials WHERE status = 'done'");
  while (q.step()) done.insert(q.col_text(0));
  return done;
}

std::int64_t Store::begin_run(int jobs, const std::string& argv) {
  nlohmann::json prov(collect_provenance());
  try {
    Stmt q(db_, "INSERT INTO runs(started_at, jobs, argv, provenance) VALUES(?, ?, ?, ?)");
    q.text(1, now_utc()).i64(2, jobs).text(3, argv).text(4, prov.dump());
    q.step();
  } catch (const std::exception& e) {
    write_failed("record the run", e);
  }
  return sqlite3_last_insert_rowid(db_);
}

void Store::end_run(std::int64_t run_id) {
  try {
    Stmt q(db_, "UPDATE runs SET finished_at = ? WHERE run_id = ?");
    q.text(1, now_utc()).i64(2, run_id);
    q.step();
  } catch (const std::exception& e) {
    write_failed("record the end of the run", e);
  }
}

void Store::put_trial(const TrialResult& r, std::int64_t ord, std::int64_t run_id) {
  exec("BEGIN IMMEDIATE");
  try {
    {
      Stmt del(db_, "DELETE FROM curves WHERE trial_id = ?");
      del.text(1, r.trial_id);
      del.step();
    }
    {
      Stmt q(db_,
             "INSERT OR REPLACE INTO trials(trial_id, ord, cell_id, cell, factors, seed, status,"
             " error, digest, wall_s, env_steps, config, run_id, finished_at)"
             " VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
      q.text(1, r.trial_id).i64(2, ord).text(3, r.cell_id).text(4, r.cell);
      q.text(5, nlohmann::json(r.factors).dump()).i64(6, static_cast<std::int64_t>(r.seed));
      q.text(7, r.status).text(8, r.error).text(9, r.digest).real(10, r.wall_s);
      q.i64(11, r.env_steps).text(12, r.config.dump()).i64(13, run_id).text(14, now_utc());
      q.step();
    }
    Stmt c(db_, "INSERT INTO curves(trial_id, name, n, x, y) VALUES(?,?,?,?,?)");
    for (const auto& [name, s] : r.log.curves()) {
      c.text(1, r.trial_id).text(2, name).i64(3, static_cast<std::int64_t>(s.x.size()));
      c.blob(4, s.x).blob(5, s.y);
      c.step();
      sqlite3_reset(c.s);
    }
    {
      Stmt p(db_, "INSERT OR REPLACE INTO params(trial_id, n, data) VALUES(?,?,?)");
      p.text(1, r.trial_id).i64(2, static_cast<std::int64_t>(r.params.size())).blob(3, r.params);
      p.step();
    }
    fault_point("store-commit");  // the fault soak: die inside the transaction
    exec("COMMIT");
  } catch (const std::exception& e) {
    write_failed("store trial " + r.trial_id + " (" + r.cell + " seed " + std::to_string(r.seed) + ")", e);
  }
}

void Store::set_digest(const std::string& trial_id, const std::string& digest) {
  Stmt q(db_, "UPDATE trials SET digest = ? WHERE trial_id = ?");
  q.text(1, digest).text(2, trial_id);
  q.step();
}

void Store::unreadable(const std::exception& e) const {
  throw BadInput(db_path_ + ": cannot read the store (corrupt, or not written by erts): " + e.what());
}

namespace {
// f(), any exception but a BadInput handed to `on_error` (which throws its own).
template <class F, class OnError>
auto guarded(F&& f, OnError&& on_error) -> decltype(f()) {
  try {
    return f();
  } catch (const BadInput&) {
    throw;
  } catch (const std::exception& e) {
    on_error(e);
    throw;  // not reached: on_error throws
  }
}
}  // namespace

EvalSpec Store::eval() const {
  return guarded([&] { return eval_rows(); }, [&](const std::exception& e) { unreadable(e); });
}

StudyResults Store::load() const {
  return guarded([&] { return load_rows(); }, [&](const std::exception& e) { unreadable(e); });
}

EvalSpec Store::eval_rows() const {
  auto j = nlohmann::json::parse(meta("eval").value_or("{}"));
  EvalSpec e;
  e.every = j.value("every", e.every);
  e.episodes = j.value("episodes", e.episodes);
  e.greedy = j.value("greedy", e.greedy);
  return e;
}

StudyResults Store::load_rows() const {
  StudyResults out;
  auto json_meta = [&](const char* key) {
    auto v = meta(key);
    return v && !v->empty() ? nlohmann::json::parse(*v) : nlohmann::json();
  };
  out.study = meta("study").value_or("");
  out.title = meta("title").value_or("");
  out.manifest_path = meta("manifest_path").value_or("");
  out.manifest_text = meta("manifest_text").value_or("");
  if (auto cells = json_meta("cells"); cells.is_array())
    for (const auto& c : cells) out.cells.push_back(c.get<std::string>());
  out.metrics = json_meta("metrics");
  out.report = json_meta("report");
  {
    Stmt q(db_, "SELECT provenance FROM runs ORDER BY run_id DESC LIMIT 1");
    if (q.step()) {
      auto p = nlohmann::json::parse(q.col_text(0));
      for (auto it = p.begin(); it != p.end(); ++it) out.provenance[it.key()] = it.value();
    }
  }
  std::map<std::string, std::size_t> index;
  {
    Stmt q(db_,
           "SELECT trial_id, cell_id, cell, factors, seed, status, error, digest, wall_s,"
           " env_steps, config FROM trials ORDER BY ord, trial_id");
    while (q.step()) {
      TrialResult r;
      r.trial_id = q.col_text(0);
      r.cell_id = q.col_text(1);
      r.cell = q.col_text(2);
      auto f = nlohmann::json::parse(q.col_text(3));
      for (auto it = f.begin(); it != f.end(); ++it) r.factors[it.key()] = it.value();
      r.seed = static_cast<std::uint64_t>(q.col_i64(4));
      r.status = q.col_text(5);
      r.error = q.col_text(6);
      r.digest = q.col_text(7);
      r.wall_s = q.col_real(8);
      r.env_steps = q.col_i64(9);
      r.config = nlohmann::json::parse(q.col_text(10));
      index[r.trial_id] = out.trials.size();
      out.trials.push_back(std::move(r));
    }
  }
  Stmt c(db_, "SELECT trial_id, name, x, y FROM curves");
  while (c.step()) {
    auto it = index.find(c.col_text(0));
    if (it == index.end()) continue;
    Series& s = out.trials[it->second].log.series(c.col_text(1));
    s.x = c.col_doubles(2);
    s.y = c.col_doubles(3);
  }
  for (auto& t : out.trials) t.params_stored = false;
  bool has_params = false;
  {
    Stmt q(db_, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = 'params'");
    has_params = q.step();
  }
  if (has_params) {
    Stmt p(db_, "SELECT trial_id, data FROM params");
    while (p.step()) {
      auto it = index.find(p.col_text(0));
      if (it == index.end()) continue;
      out.trials[it->second].params = p.col_doubles(1);
      out.trials[it->second].params_stored = true;
    }
  }
  return out;
}

StudyResults load_results(const std::string& dir) { return Store(dir, Store::Mode::read).load(); }

std::optional<std::string> check_stored_digest(const TrialResult& t) {
  if (!t.params_stored) return std::nullopt;
  const std::string now = trial_digest(t.log, t.params);
  if (now == t.digest) return std::string();
  return t.cell + " seed " + std::to_string(t.seed) + " (" + t.trial_id + "): stored digest " +
         t.digest + ", its stored curves and parameters give " + now;
}

DigestCheck check_stored_digests(const StudyResults& r) {
  DigestCheck c;
  for (const auto& t : r.trials) {
    auto m = check_stored_digest(t);
    if (!m)
      ++c.unchecked;
    else if (!m->empty())
      c.mismatches.push_back(std::move(*m));
  }
  return c;
}

namespace {
std::vector<TrialRow> trial_rows_of(sqlite3* db) {
  std::vector<TrialRow> rows;
  Stmt q(db, "SELECT trial_id, cell, status, digest, finished_at, seed, ord FROM trials ORDER BY ord, trial_id");
  while (q.step()) {
    TrialRow r;
    r.trial_id = q.col_text(0);
    r.cell = q.col_text(1);
    r.status = q.col_text(2);
    r.digest = q.col_text(3);
    r.finished_at = q.col_text(4);
    r.seed = static_cast<std::uint64_t>(q.col_i64(5));
    r.ord = q.col_i64(6);
    rows.push_back(std::move(r));
  }
  return rows;
}

std::map<std::string, std::string> all_meta_of(sqlite3* db) {
  std::map<std::string, std::string> m;
  Stmt q(db, "SELECT key, value FROM meta");
  while (q.step()) m[q.col_text(0)] = q.col_text(1);
  return m;
}

bool has_schema_of(sqlite3* db) {
  Stmt q(db, "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = 'trials'");
  return q.step() && q.col_i64(0) > 0;
}

std::vector<RunRow> runs_of(sqlite3* db) {
  std::vector<RunRow> v;
  Stmt q(db, "SELECT run_id, started_at, finished_at, jobs, argv, provenance FROM runs ORDER BY run_id");
  while (q.step()) {
    RunRow r;
    r.run_id = q.col_i64(0);
    r.started_at = q.col_text(1);
    r.finished_at = q.col_text(2);
    r.jobs = q.col_i64(3);
    r.argv = q.col_text(4);
    r.provenance = q.col_text(5);
    v.push_back(std::move(r));
  }
  return v;
}
}  // namespace

// The readers above, reporting an unreadable store as load() does, naming its file.
std::vector<TrialRow> Store::trial_rows() const {
  return guarded([&] { return trial_rows_of(db_); }, [&](const std::exception& e) { unreadable(e); });
}

std::map<std::string, std::string> Store::all_meta() const {
  return guarded([&] { return all_meta_of(db_); }, [&](const std::exception& e) { unreadable(e); });
}

bool Store::has_schema() const {
  return guarded([&] { return has_schema_of(db_); }, [&](const std::exception& e) { unreadable(e); });
}

std::vector<RunRow> Store::runs() const {
  return guarded([&] { return runs_of(db_); }, [&](const std::exception& e) { unreadable(e); });
}

void Store::set_all_meta(const std::map<std::string, std::string>& meta) {
  try {
    exec("BEGIN IMMEDIATE");
    exec("DELETE FROM meta");
    for (const auto& [k, v] : meta) set_meta(k, v);
    exec("COMMIT");
  } catch (const std::exception& e) {
    write_failed("record the manifest", e);
  }
}

std::int64_t Store::import_run(const std::string& shard, const RunRow& r) {
  try {
    {
      Stmt q(db_, "SELECT run_id FROM merged_runs WHERE shard = ? AND shard_run_id = ?");
      q.text(1, shard).i64(2, r.run_id);
      if (q.step()) {
        const std::int64_t id = q.col_i64(0);
        Stmt up(db_, "UPDATE runs SET finished_at = ? WHERE run_id = ?");
        up.text(1, r.finished_at).i64(2, id);
        up.step();
        return id;
      }
    }
    exec("BEGIN IMMEDIATE");
    Stmt q(db_, "INSERT INTO runs(started_at, finished_at, jobs, argv, provenance) VALUES(?, ?, ?, ?, ?)");
    q.text(1, r.started_at).text(2, r.finished_at).i64(3, r.jobs).text(4, r.argv).text(5, r.provenance);
    q.step();
    const std::int64_t id = sqlite3_last_insert_rowid(db_);
    Stmt m(db_, "INSERT INTO merged_runs(shard, shard_run_id, run_id) VALUES(?, ?, ?)");
    m.text(1, shard).i64(2, r.run_id).i64(3, id);
    m.step();
    exec("COMMIT");
    return id;
  } catch (const std::exception& e) {
    write_failed("record the runs of " + shard, e);
  }
}

}  // namespace erts::study
