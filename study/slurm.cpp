#include "study/slurm.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/files.hpp"
#include "core/params.hpp"
#include "reports/report.hpp"
#include "study/manifest.hpp"
#include "study/scheduler.hpp"
#include "study/shared_lock.hpp"
#include "study/store.hpp"
#include "study/unfinished.hpp"

namespace erts::study::slurm {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  std::size_t i = 0;
  while (i < s.size() && s[i] == ' ') ++i;
  return s.substr(i);
}

// Written beside, then renamed over: a reader on another node sees the old file or the new one.
void write_atomic(const fs::path& p, const std::string& text, bool executable = false) {
  const fs::path tmp = p.string() + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream f(tmp, std::ios::binary);
    f << text;
    f.flush();
    if (!f) throw BadInput(tmp.string() + ": cannot write");
  }
  if (executable)
    fs::permissions(tmp, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                    fs::perm_options::add);
  fs::rename(tmp, p);
}

fs::path slurm_dir(const std::string& dir) { return fs::path(dir) / "slurm"; }
fs::path shards_dir(const std::string& dir) { return fs::path(dir) / "shards"; }

struct Plan {
  int k = 0;
  fs::path folder;
  json j;
  std::string array_job() const {
    std::string id = j.value("array_job", "");
    if (id.empty()) id = trim(read_file(folder / "array_job").value_or(""));
    return id;
  }
  std::string merge_job() const { return j.value("merge_job", ""); }
  std::vector<std::vector<std::string>> tasks() const {
    return j.at("tasks").get<std::vector<std::vector<std::string>>>();
  }
};

std::vector<Plan> load_plans(const std::string& dir) {
  std::vector<Plan> plans;
  std::error_code ec;
  if (!fs::is_directory(slurm_dir(dir), ec)) return plans;
  for (const auto& e : fs::directory_iterator(slurm_dir(dir))) {
    const std::string name = e.path().filename().string();
    if (!e.is_directory() || name.empty() ||
        name.find_first_not_of("0123456789") != std::string::npos)
      continue;
    if (!fs::exists(e.path() / "plan.json")) continue;
    Plan p;
    p.k = std::stoi(name);
    p.folder = fs::absolute(e.path());  // run_task changes directory afterwards
    try {
      p.j = json::parse(read_file(e.path() / "plan.json").value_or(""));
    } catch (const std::exception& ex) {
      throw BadInput((e.path() / "plan.json").string() + ": unreadable: " + ex.what());
    }
    plans.push_back(std::move(p));
  }
  std::sort(plans.begin(), plans.end(), [](const Plan& a, const Plan& b) { return a.k < b.k; });
  return plans;
}

Plan load_plan(const std::string& dir, int k) {
  for (auto& p : load_plans(dir))
    if (p.k == k) return p;
  throw BadInput(dir + ": no submission " + std::to_string(k) + " (" +
                 (slurm_dir(dir) / std::to_string(k) / "plan.json").string() + ")");
}

std::vector<fs::path> shard_files(const std::string& dir) {
  std::vector<fs::path> v;
  std::error_code ec;
  if (!fs::is_directory(shards_dir(dir), ec)) return v;
  for (const auto& e : fs::directory_iterator(shards_dir(dir)))
    if (e.is_regular_file() && e.path().extension() == ".sqlite") v.push_back(e.path());
  std::sort(v.begin(), v.end());
  return v;
}

// A store's name in messages: relative to DIR (shards/123_0.sqlite, results.sqlite).
std::string short_name(const std::string& dir, const fs::path& p) {
  return fs::path(p).lexically_relative(dir).string();
}

struct StoreView {
  std::string name;  // short name
  fs::path path;
  std::map<std::string, std::string> meta;
  std::vector<RunRow> runs;
  std::vector<TrialRow> rows;
};

// `shared`: how the store is locked (StoreFile::shared): a shard always through SQLite's
// unix-dotfile VFS; DIR/results.sqlite as its folder says (a local run's is WAL, which that
// VFS cannot open).
// A shard with no tables yet (its task has just created it) is an empty view.
StoreView view(const std::string& dir, const fs::path& db, std::optional<bool> shared) {
  Store s(dir, Store::Mode::read, {db.string(), shared});
  if (!s.has_schema()) return {short_name(dir, db), db, {}, {}, {}};
  return {short_name(dir, db), db, s.all_meta(), s.runs(), s.trial_rows()};
}

// Every store of DIR holding trials: results.sqlite first, then the shards in name order.
std::vector<StoreView> all_stores(const std::string& dir) {
  std::vector<StoreView> v;
  if (fs::exists(fs::path(dir) / "results.sqlite"))
    v.push_back(view(dir, fs::path(dir) / "results.sqlite", std::nullopt));
  for (const auto& p : shard_files(dir)) v.push_back(view(dir, p, true));
  return v;
}

// The active tasks of array job `job`: task index -> state (PENDING, RUNNING, ...). BadInput
// when squeue cannot say (a rerun must not start a trial a queued task will run).
std::map<int, std::string> active_tasks(const std::string& job) {
  CommandOut o = run_shell("squeue -h -r -j " + sh_quote(job) + " -o '%i %T'", true);
  std::map<int, std::string> tasks;
  if (o.rc != 0) {
    if (o.out.find("Invalid job id") != std::string::npos) return tasks;
    throw BadInput("cannot ask squeue whether job " + job + " is still queued or running (" +
                   trim(o.out) + "); refusing to submit its trials a second time");
  }
  std::istringstream s(o.out);
  for (std::string id, state; s >> id >> state;) {
    if (slurm_state_ended(state)) continue;
    const auto us = id.find('_');
    if (us == std::string::npos) continue;
    const std::string rest = id.substr(us + 1);
    if (!rest.empty() && rest[0] == '[') {
      // A pending range not yet split ("123_[0-3%2]"): every task in it.
      std::string r = rest.substr(1, rest.find_first_of("%]") - 1);
      std::istringstream parts(r);
      for (std::string part; std::getline(parts, part, ',');) {
        const auto dash = part.find('-');
        const int a = std::atoi(part.substr(0, dash).c_str());
        const int b = dash == std::string::npos ? a : std::atoi(part.substr(dash + 1).c_str());
        for (int t = a; t <= b; ++t) tasks[t] = state;
      }
    } else {
      tasks[std::atoi(rest.c_str())] = state;
    }
  }
  return tasks;
}

// State of a plain job: "" when squeue no longer lists it.
std::string job_state(const std::string& job) {
  CommandOut o = run_shell("squeue -h -j " + sh_quote(job) + " -o %T", true);
  if (o.rc != 0) return o.out.find("Invalid job id") != std::string::npos ? "" : "unknown";
  const std::string state = trim(o.out);
  return slurm_state_ended(state) ? "" : state;
}

std::string own_executable() {
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw BadInput("cannot find the erts executable (/proc/self/exe): " + ec.message());
  return exe.string();
}

const std::set<std::string> kReservedOptions = {"array",  "output",   "error",  "chdir",
                                                "D",      "o",        "e",      "a",
                                                "wrap",   "parsable", "dependency", "d",
                                                "test-only"};

}  // namespace

std::map<std::string, std::string> sbatch_options(const StudySpec& spec,
                                                  const std::vector<std::string>& options) {
  std::map<std::string, std::string> o = spec.slurm;
  for (const auto& kv : options) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
      throw BadInput("--slurm " + kv + ": expected key=value (an sbatch option: partition=short)");
    o[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  // An sbatch long option's name: [A-Za-z][A-Za-z0-9_-]*.
  const auto option_name = [](const std::string& k) {
    const auto letter = [](char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); };
    return !k.empty() && letter(k[0]) && std::all_of(k.begin(), k.end(), [&](char c) {
      return letter(c) || (c >= '0' && c <= '9') || c == '_' || c == '-';
    });
  };
  for (const auto& [k, v] : o) {
    if (!option_name(k))
      throw BadInput("slurm option '" + k + "': expected an sbatch long option name (partition, time, mem, account, ...)");
    if (kReservedOptions.count(k))
      throw BadInput("slurm option '" + k + "': erts sets --" + k + " itself");
    if (v.find_first_of("\n\r") != std::string::npos)
      throw BadInput("slurm option '" + k + "': the value must be one line");
  }
  return o;
}

int submit(const StudySpec& spec, const std::string& dir, const SubmitOptions& opts,
           std::ostream& out, std::ostream& err) {
  const auto sbatch = sbatch_options(spec, opts.options);
  const std::string exe = own_executable();
  if (!opts.dry_run && run_shell("command -v sbatch >/dev/null 2>&1").rc != 0)
    throw BadInput("--backend slurm: sbatch is not on PATH (use --dry-run to write the script only)");
  if (fs::exists(fs::path(dir) / "results.sqlite") && !is_shared_folder(dir))
    throw BadInput(dir + ": holds a local run's store (results.sqlite, WAL); the Slurm backend "
                   "needs a folder of its own: choose another --out");

  std::error_code ec;
  fs::create_directories(slurm_dir(dir), ec);
  if (ec) throw BadInput(dir + ": cannot create " + slurm_dir(dir).string() + ": " + ec.message());
  SharedLock lock((slurm_dir(dir) / "submit.lock").string(), dir + " (a submission)");

  const std::vector<Plan> plans = load_plans(dir);
  for (const auto& p : plans)
    if (p.j.value("manifest_hash", "") != spec.manifest_hash)
      throw BadInput(dir + ": submission " + std::to_string(p.k) + " ran manifest hash " +
                     p.j.value("manifest_hash", "") + ", this manifest is " + spec.manifest_hash +
                     " (changed cells, seeds or evaluation); choose another --out");
  // Trials an earlier array task still queued or running will run: not again. Asked before
  // the stores are read, so that a task ending in between has its trials in a store by then
  // (asked after, such a task's trials would be neither active nor done: run twice).
  std::set<std::string> active;
  std::vector<std::string> active_jobs;
  for (const auto& p : plans) {
    const std::string job = p.array_job();
    if (job.empty()) continue;
    const auto tasks = active_tasks(job);
    if (tasks.empty()) continue;
    active_jobs.push_back(job);
    const auto plan_tasks = p.tasks();
    for (const auto& [t, state] : tasks)
      if (t >= 0 && static_cast<std::size_t>(t) < plan_tasks.size())
        for (const auto& id : plan_tasks[static_cast<std::size_t>(t)]) active.insert(id);
  }

  const std::vector<StoreView> stores = all_stores(dir);
  std::set<std::string> done;
  for (const auto& s : stores) {
    auto h = s.meta.find("manifest_hash");
    if (h != s.meta.end() && h->second != spec.manifest_hash)
      throw BadInput(dir + "/" + s.name + ": holds manifest hash " + h->second + ", this manifest is " +
                     spec.manifest_hash + "; choose another --out");
    for (const auto& r : s.rows)
      if (r.status == "done") done.insert(r.trial_id);
  }

  const std::vector<Trial> trials = spec.trials();
  std::vector<std::string> todo, all;
  for (const auto& t : trials) {
    all.push_back(t.id);
    if (!done.count(t.id) && !active.count(t.id)) todo.push_back(t.id);
  }
  std::size_t n_active = 0;
  for (const auto& id : all)
    if (active.count(id) && !done.count(id)) ++n_active;
  if (todo.empty()) {
    err << "erts: nothing to submit: " << done.size() << " of " << all.size() << " trials done";
    if (n_active) {
      err << ", " << n_active << " queued or running in job(s)";
      for (const auto& j : active_jobs) err << " " << j;
    }
    err << (n_active || done.size() < all.size() ? "" : "; `erts merge " + dir + "` folds the shards into results.sqlite")
        << "\n";
    out << "submitted nothing\n";
    return 0;
  }

  // Submission k: the next free number (mkdir is atomic; the submit lock is held anyway).
  int k = plans.empty() ? 1 : plans.back().k + 1;
  while (!fs::create_directory(slurm_dir(dir) / std::to_string(k), ec)) {
    if (ec) throw BadInput(slurm_dir(dir).string() + ": cannot create a submission folder: " + ec.message());
    ++k;
  }
  const fs::path folder = slurm_dir(dir) / std::to_string(k);
  fs::create_directories(folder / "logs");
  const std::size_t per = static_cast<std::size_t>(std::max(1, opts.trials_per_task));
  json tasks = json::array();
  for (std::size_t i = 0; i < todo.size(); i += per)
    tasks.push_back(std::vector<std::string>(todo.begin() + static_cast<std::ptrdiff_t>(i),
                                             todo.begin() + static_cast<std::ptrdiff_t>(std::min(todo.size(), i + per))));
  const std::string cwd = fs::current_path().string();
  json plan = {{"submission", k},
               {"study", spec.name},
               {"manifest", opts.manifest},
               {"dir", dir},
               {"cwd", cwd},
               {"sets", opts.sets},
               {"seeds", opts.seeds ? json(*opts.seeds) : json(nullptr)},
               {"checkpoint_every", opts.checkpoint_every_s},
               {"manifest_hash", spec.manifest_hash},
               {"erts", exe},
               {"sbatch", sbatch},
               {"all_trials", all},
               {"tasks", tasks},
               {"created_at", now_utc()},
               {"array_job", ""},
               {"merge_job", ""}};
  write_atomic(folder / "plan.json", plan.dump(2) + "\n");

  const std::string logs = fs::absolute(folder / "logs").lexically_normal().string();
  std::ostringstream common;
  for (const auto& [key, v] : sbatch) common << "#SBATCH --" << key << "=" << v << "\n";
  std::ostringstream array;
  array << "#!/bin/bash\n"
        << "# erts: study " << spec.name << ", submission " << k << ": " << tasks.size()
        << " array task(s) for " << todo.size() << " trial(s) (" << (folder / "plan.json").string()
        << ").\n# Each task runs its trials into " << dir
        << "/shards/<array job>_<task>.sqlite; erts merge " << dir << " folds them.\n"
        << "#SBATCH --job-name=erts-" << spec.name << "\n"
        << "#SBATCH --array=0-" << (tasks.size() - 1) << "\n"
        << "#SBATCH --output=" << logs << "/task-%A_%a.out\n"
        << "#SBATCH --chdir=" << cwd << "\n"
        << common.str() << "exec " << sh_quote(exe) << " slurm-task " << sh_quote(dir)
        << " --submission " << k << " --task \"$SLURM_ARRAY_TASK_ID\"\n";
  std::ostringstream merge;
  merge << "#!/bin/bash\n"
        << "# erts: merge the shards of study " << spec.name << " into " << dir
        << "/results.sqlite and write its report (after submission " << k << "'s array).\n"
        << "#SBATCH --job-name=erts-merge-" << spec.name << "\n"
        << "#SBATCH --output=" << logs << "/merge-%j.out\n"
        << "#SBATCH --chdir=" << cwd << "\n"
        << common.str() << "exec " << sh_quote(exe) << " merge " << sh_quote(dir) << "\n";
  write_atomic(folder / "array.sh", array.str(), true);
  write_atomic(folder / "merge.sh", merge.str(), true);
  err << "erts: submission " << k << ": " << tasks.size() << " array task(s) for " << todo.size()
      << " trial(s) (" << done.size() << " done, " << n_active << " queued or running elsewhere), "
      << (folder / "array.sh").string() << "\n";
  if (opts.dry_run) {
    err << "erts: --dry-run: nothing submitted; submit with\n  sbatch " << (folder / "array.sh").string()
        << "\n  sbatch --dependency=afterany:<array job id> " << (folder / "merge.sh").string() << "\n";
    out << "script " << (folder / "array.sh").string() << "\n";
    return 0;
  }

  auto sbatch_parsable = [&](const std::string& args) -> std::string {
    CommandOut o = run_shell("sbatch --parsable " + args, true);
    std::string id = trim(o.out);
    if (auto semi = id.find(';'); semi != std::string::npos) id = id.substr(0, semi);
    if (o.rc != 0 || id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
      return "!" + trim(o.out);
    return id;
  };
  const std::string array_job = sbatch_parsable(sh_quote((folder / "array.sh").string()));
  if (array_job[0] == '!') {
    fs::remove_all(folder, ec);
    err << "erts: sbatch failed: " << array_job.substr(1) << "\n";
    return 1;
  }
  plan["array_job"] = array_job;
  write_atomic(folder / "plan.json", plan.dump(2) + "\n");
  std::string deps = "afterany:" + array_job;
  for (const auto& j : active_jobs) deps += ":" + j;
  const std::string merge_job =
      sbatch_parsable("--dependency=" + deps + " " + sh_quote((folder / "merge.sh").string()));
  if (merge_job[0] == '!') {
    err << "erts: the array is submitted (job " << array_job << ") but the merge job was not: "
        << merge_job.substr(1) << "; run `erts merge " << dir << "` when the array has finished\n";
    out << "array_job " << array_job << "\n";
    return 1;
  }
  plan["merge_job"] = merge_job;
  write_atomic(folder / "plan.json", plan.dump(2) + "\n");
  err << "erts: submitted array job " << array_job << " and merge job " << merge_job << " (after "
      << deps.substr(9) << "); `erts status " << dir << "` follows them\n";
  out << "array_job " << array_job << "\nmerge_job " << merge_job << "\n";
  return 0;
}

int run_task(const std::string& dir_arg, int submission, int task, std::ostream& err) {
  Plan plan = load_plan(dir_arg, submission);
  const auto tasks = plan.tasks();
  if (task < 0 || static_cast<std::size_t>(task) >= tasks.size())
    throw BadInput("submission " + std::to_string(submission) + " has " +
                   std::to_string(tasks.size()) + " task(s), not task " + std::to_string(task));
  // Paths in the plan are relative to the submitting directory (sbatch --chdir).
  const std::string cwd = plan.j.value("cwd", "");
  if (!cwd.empty() && ::chdir(cwd.c_str()) != 0)
    throw BadInput("cannot enter the submitting directory " + cwd);
  const std::string dir = plan.j.value("dir", dir_arg);
  std::optional<int> seeds;
  if (plan.j.contains("seeds") && plan.j["seeds"].is_number_integer()) seeds = plan.j["seeds"].get<int>();
  const StudySpec spec = load_study(plan.j.at("manifest").get<std::string>(),
                                    plan.j.value("sets", std::vector<std::string>{}), seeds);
  if (spec.manifest_hash != plan.j.value("manifest_hash", ""))
    throw BadInput(plan.j.at("manifest").get<std::string>() + ": changed since submission " +
                   std::to_string(submission) + " (hash " + spec.manifest_hash + ", submitted " +
                   plan.j.value("manifest_hash", "") + "); resubmit");

  const char* array_env = std::getenv("SLURM_ARRAY_JOB_ID");
  const std::string array_job = array_env ? array_env : "";
  if (!array_job.empty() && !fs::exists(plan.folder / "array_job"))
    write_atomic(plan.folder / "array_job", array_job + "\n");
  const std::string shard_name =
      (array_job.empty() ? "local" + std::to_string(submission) : array_job) + "_" + std::to_string(task);
  const fs::path shard = shards_dir(dir) / (shard_name + ".sqlite");

  // Done in another store already (a hand-submitted script run twice, an overlapping rerun):
  // not again. This shard's own done trials are skipped by run_study.
  std::set<std::string> only(tasks[static_cast<std::size_t>(task)].begin(),
                             tasks[static_cast<std::size_t>(task)].end());
  std::size_t elsewhere = 0;
  for (const auto& s : all_stores(dir)) {
    if (s.path == shard) continue;
    for (const auto& r : s.rows)
      if (r.status == "done" && only.erase(r.trial_id)) ++elsewhere;
  }
  if (elsewhere)
    err << "erts: " << elsewhere << " trial(s) of this task are done in another store already\n";
  if (only.empty()) {
    err << "erts: nothing left to run in task " << task << " of submission " << submission << "\n";
    return 0;
  }
  fs::create_directories(shards_dir(dir));
  SchedulerOptions o;
  const char* cpus = std::getenv("SLURM_CPUS_PER_TASK");
  o.jobs = cpus && std::atoi(cpus) > 0 ? std::atoi(cpus) : 1;
  o.terminal = false;
  o.checkpoint_every_s = plan.j.value("checkpoint_every", 60.0);
  o.argv = "erts slurm-task " + dir + " --submission " + std::to_string(submission) + " --task " +
           std::to_string(task) + (array_job.empty() ? "" : " (slurm job " + shard_name + ")");
  o.store_db = shard.string();
  o.only = &only;
  o.progress = &err;
  RunSummary sum = run_study(spec, dir, default_registries(), o);
  err << "erts: task " << task << ": " << sum.ran << " trial(s) run into " << shard.string() << "\n";
  if (sum.failed.empty()) return 0;
  for (const auto& f : sum.failed)
    err << "  failed: " << f.cell << " seed " << f.seed << " (" << f.trial_id << "): " << f.error << "\n";
  return 1;
}

int merge(const std::string& dir, std::ostream& out, std::ostream& err) {
  if (!fs::is_directory(dir)) throw BadInput(dir + ": no such study folder");
  const std::vector<fs::path> shards = shard_files(dir);
  if (shards.empty()) throw BadInput(dir + ": no shards to merge (" + shards_dir(dir).string() + "/*.sqlite)");
  std::vector<StoreView> views;
  // A shard with no tables or no study recorded yet (a task that is starting, or one killed
  // while it started) holds nothing to merge.
  for (const auto& p : shards)
    if (auto v = view(dir, p, true); v.meta.count("manifest_hash") || !v.rows.empty())
      views.push_back(std::move(v));
  if (views.empty()) throw BadInput(dir + ": no shards to merge (the shards under " + shards_dir(dir).string() + " hold no study yet)");
  std::optional<StoreView> merged_before;
  if (fs::exists(fs::path(dir) / "results.sqlite"))
    merged_before = view(dir, fs::path(dir) / "results.sqlite", std::nullopt);

  // One manifest and one build, or nothing is merged.
  std::vector<std::string> problems;
  {
    std::map<std::string, std::vector<std::string>> by_hash, by_build;
    for (const auto& v : views) {
      auto h = v.meta.find("manifest_hash");
      by_hash[h == v.meta.end() ? "(none)" : h->second].push_back(v.name);
      for (const auto& r : v.runs) {
        auto& names = by_build[build_provenance(r.provenance).dump()];
        if (names.empty() || names.back() != v.name) names.push_back(v.name);
      }
    }
    if (merged_before && merged_before->meta.count("manifest_hash") && !merged_before->rows.empty())
      by_hash[merged_before->meta["manifest_hash"]].push_back("results.sqlite");
    auto describe = [](const std::map<std::string, std::vector<std::string>>& m) {
      std::string s;
      for (const auto& [key, names] : m) {
        s += "\n    " + key + ":";
        for (const auto& n : names) s += " " + n;
      }
      return s;
    };
    if (by_hash.size() > 1)
      problems.push_back("the stores come from different manifests (manifest hash: stores):" + describe(by_hash));
    if (by_build.size() > 1)
      problems.push_back("the shards were computed by different builds (build provenance: shards):" +
                         describe(by_build));
  }

  // A trial done in two stores must have the same digest in both.
  struct Source {
    std::size_t view;  // index into views; views.size() = results.sqlite
    std::string digest, status, finished_at;
    std::int64_t ord;
  };
  std::map<std::string, std::vector<Source>> sources;
  std::map<std::string, TrialRow> rows;
  for (std::size_t i = 0; i < views.size(); ++i)
    for (const auto& r : views[i].rows) {
      sources[r.trial_id].push_back({i, r.digest, r.status, r.finished_at, r.ord});
      rows.emplace(r.trial_id, r);
    }
  std::map<std::string, std::string> before;  // results.sqlite: trial -> digest (done)
  if (merged_before)
    for (const auto& r : merged_before->rows)
      if (r.status == "done") before[r.trial_id] = r.digest;
  auto name_of = [&](std::size_t i) { return i < views.size() ? views[i].name : std::string("results.sqlite"); };
  for (const auto& [id, src] : sources) {
    std::vector<Source> done;
    for (const auto& s : src)
      if (s.status == "done") done.push_back(s);
    if (auto b = before.find(id); b != before.end()) done.push_back({views.size(), b->second, "done", "", 0});
    for (std::size_t a = 0; a < done.size(); ++a)
      for (std::size_t b = a + 1; b < done.size(); ++b)
        if (done[a].digest != done[b].digest) {
          const auto& r = rows[id];
          problems.push_back("trial " + id + " (" + r.cell + " seed " + std::to_string(r.seed) +
                             ") has digest " + done[a].digest + " in " + name_of(done[a].view) +
                             " but " + done[b].digest + " in " + name_of(done[b].view));
        }
  }
  if (!problems.empty()) {
    err << "erts merge: " << dir << ": refusing to merge (nothing written):\n";
    for (const auto& p : problems) err << "  " << p << "\n";
    return 1;
  }

  // Which store each trial is taken from: a done row (the first shard holding it), else the
  // latest failed one; a trial results.sqlite holds as done already is kept as it is.
  std::map<std::size_t, std::vector<std::string>> take;  // view -> trial ids
  for (const auto& [id, src] : sources) {
    if (before.count(id)) continue;
    const Source* best = nullptr;
    for (const auto& s : src)
      if (s.status == "done") {
        best = &s;
        break;
      }
    if (!best)
      for (const auto& s : src)
        if (!best || s.finished_at >= best->finished_at) best = &s;
    take[best->view].push_back(id);
  }

  std::size_t written = 0;
  {
    Store merged(dir, Store::Mode::write, {"", true});
    merged.set_all_meta(views.front().meta);
    for (std::size_t i = 0; i < views.size(); ++i) {
      std::map<std::int64_t, std::int64_t> run_ids;  // shard run -> merged run
      for (const auto& r : views[i].runs) run_ids[r.run_id] = merged.import_run(views[i].name, r);
      auto it = take.find(i);
      if (it == take.end()) continue;
      const std::set<std::string> wanted(it->second.begin(), it->second.end());
      const StudyResults full = Store(dir, Store::Mode::read, {views[i].path.string(), true}).load();
      // Recorded as the shard's latest run (a requeued task's shard has several).
      for (const auto& r : full.trials) {
        if (!wanted.count(r.trial_id)) continue;
        std::int64_t run = run_ids.empty() ? 0 : run_ids.rbegin()->second;
        merged.put_trial(r, rows[r.trial_id].ord, run);
        ++written;
      }
    }
  }
  const StudyResults all = load_results(dir);
  std::size_t done = 0, failed = 0;
  for (const auto& t : all.trials) (t.status == "done" ? done : failed) += 1;
  std::size_t total = 0;
  {
    auto m = views.front().meta;
    try {
      total = json::parse(m["cells"]).size() * json::parse(m["seeds"]).size();
    } catch (const std::exception&) {
      total = all.trials.size();
    }
  }
  err << "erts merge: " << shards.size() << " shard(s) into " << dir << "/results.sqlite: " << written
      << " trial(s) new; " << done << " done, " << failed << " failed, "
      << (total > all.trials.size() ? total - all.trials.size() : 0) << " not run, of " << total << "\n";
  bool report_ok = true;
  try {
    write_report(all, dir);
  } catch (const std::exception& e) {
    report_ok = false;
    err << "erts merge: the report failed (" << e.what() << "); retry with `erts report " << dir << "`\n";
  }
  if (report_ok) out << "erts merge: wrote " << dir << "/results.sqlite and " << dir << "/report.md\n";
  if (failed) {
    err << "erts merge: " << failed << " trial(s) failed:\n";
    for (const auto& t : all.trials)
      if (t.status != "done")
        err << "  " << t.cell << " seed " << t.seed << " (" << t.trial_id << "): " << t.error << "\n";
  }
  return failed || !report_ok ? 1 : 0;
}

int status(const std::string& dir, std::ostream& out, std::ostream& err) {
  if (!fs::is_directory(dir)) throw BadInput(dir + ": no such study folder");
  const std::vector<Plan> plans = load_plans(dir);
  const std::vector<StoreView> stores = all_stores(dir);
  if (plans.empty() && stores.empty()) throw BadInput(dir + ": neither submissions (slurm/) nor stores");

  std::vector<std::string> all;
  if (!plans.empty()) all = plans.back().j.at("all_trials").get<std::vector<std::string>>();
  std::map<std::string, std::string> state;  // trial -> done / failed
  std::string study;
  std::size_t total_meta = 0;
  for (const auto& s : stores) {
    if (study.empty() && s.meta.count("study")) study = s.meta.at("study");
    if (!total_meta && s.meta.count("cells") && s.meta.count("seeds")) {
      try {
        total_meta = json::parse(s.meta.at("cells")).size() * json::parse(s.meta.at("seeds")).size();
      } catch (const std::exception&) {
      }
    }
    for (const auto& r : s.rows) {
      auto& st = state[r.trial_id];
      if (r.status == "done" || st.empty()) st = r.status == "done" ? "done" : "failed";
    }
  }
  if (study.empty() && !plans.empty()) study = plans.back().j.value("study", "");

  std::map<std::string, std::string> live;  // trial -> running / queued
  std::vector<std::string> job_lines;
  bool squeue_ok = run_shell("command -v squeue >/dev/null 2>&1").rc == 0;
  for (const auto& p : plans) {
    const std::string job = p.array_job();
    if (job.empty()) {
      job_lines.push_back("submission " + std::to_string(p.k) + ": not submitted (dry run)");
      continue;
    }
    if (!squeue_ok) continue;
    std::map<int, std::string> tasks;
    try {
      tasks = active_tasks(job);
    } catch (const BadInput& e) {
      job_lines.push_back("submission " + std::to_string(p.k) + ": array job " + job + ": " + e.what());
      continue;
    }
    const auto plan_tasks = p.tasks();
    std::size_t running = 0, pending = 0;
    for (const auto& [t, s] : tasks) {
      const bool run = s == "RUNNING" || s == "COMPLETING" || s == "CONFIGURING";
      (run ? running : pending) += 1;
      if (t >= 0 && static_cast<std::size_t>(t) < plan_tasks.size())
        for (const auto& id : plan_tasks[static_cast<std::size_t>(t)])
          if (state[id] != "done") live[id] = run ? "running" : "queued";
    }
    std::string line = "submission " + std::to_string(p.k) + ": array job " + job + " (" +
                       std::to_string(plan_tasks.size()) + " tasks): ";
    line += tasks.empty() ? "finished" : std::to_string(running) + " running, " + std::to_string(pending) + " pending";
    const std::string mj = p.merge_job();
    if (!mj.empty()) {
      const std::string ms = job_state(mj);
      line += "; merge job " + mj + ": " + (ms.empty() ? "finished" : ms);
    }
    job_lines.push_back(line);
  }
  std::size_t total = std::max(all.size(), total_meta);
  std::size_t n_done = 0, n_failed = 0, n_running = 0, n_queued = 0;
  std::set<std::string> seen;
  for (const auto& [id, s] : state) {
    seen.insert(id);
    if (s == "done") ++n_done;
    else if (live.count(id)) (live[id] == "running" ? n_running : n_queued) += 1;
    else ++n_failed;
  }
  for (const auto& [id, s] : live)
    if (!seen.count(id)) (s == "running" ? n_running : n_queued) += 1;
  // Trials under way or stopped part-way: how far their latest checkpoints got.
  std::set<std::string> finished;
  for (const auto& [id, s] : state)
    if (s == "done") finished.insert(id);
  const auto partial = load_unfinished(dir, finished, err);
  std::size_t n_partial = 0;  // checkpointed, neither done nor live
  for (const auto& u : partial)
    if (!live.count(u.trial.trial_id) && !state.count(u.trial.trial_id)) ++n_partial;
  const std::size_t counted = n_done + n_failed + n_running + n_queued + n_partial;
  out << "study " << study << " in " << dir << ": " << total << " trials\n"
      << "  done         " << n_done << "\n"
      << "  running      " << n_running << "\n"
      << "  queued       " << n_queued << "\n"
      << "  failed       " << n_failed << "\n"
      << "  checkpointed " << n_partial << " (under way or stopped part-way: below)\n"
      << "  not started  " << (total > counted ? total - counted : 0) << "\n";
  if (plans.empty())
    job_lines.push_back("no Slurm submissions (" + slurm_dir(dir).string() +
                        "): a local run, whose running trials enter the store as they finish");
  else if (!squeue_ok)
    err << "erts status: squeue is not on PATH: running and queued trials are not known\n";
  for (const auto& l : job_lines) out << l << "\n";
  if (!partial.empty()) {
    out << "checkpointed, not finished (" << (fs::path(dir) / "checkpoints").string()
        << "): " << partial.size() << "\n";
    for (const auto& u : partial) {
      const auto* ret = u.trial.log.find("return");
      out << "  " << u.trial.cell << " seed " << u.trial.seed << " (" << u.trial.trial_id
          << "): " << u.trial.env_steps << " env steps, " << (ret ? ret->y.size() : 0)
          << " episodes, checkpoint written " << u.written_utc;
      if (u.trial.wall_s > 0) out << ", " << static_cast<long long>(u.trial.wall_s + 0.5) << " s of wall time so far";
      out << "\n";
    }
  }
  // sacct (only with accounting: slurmdbd) says how finished tasks ended.
  if (!plans.empty() && run_shell("command -v sacct >/dev/null 2>&1").rc == 0) {
    const std::string job = plans.back().array_job();
    if (!job.empty()) {
      CommandOut o = run_shell("sacct -n -X -P -j " + sh_quote(job) + " -o JobID,State", true);
      if (o.rc == 0 && !trim(o.out).empty())
        out << "sacct (array job " << job << "):\n" << o.out;
      else
        err << "erts status: sacct has nothing on job " << job << " (" << trim(o.out)
            << "); accounting may be off\n";
    }
  }
  return 0;
}

}  // namespace erts::study::slurm
