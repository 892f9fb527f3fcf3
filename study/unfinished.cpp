#include "study/unfinished.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <set>

#include "components/nn/checkpoint.hpp"

namespace erts::study {
namespace fs = std::filesystem;

namespace {

std::string mtime_utc(const fs::path& p) {
  struct stat st {};
  if (::stat(p.c_str(), &st) != 0) return "";
  std::tm tm{};
  gmtime_r(&st.st_mtime, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace

std::vector<UnfinishedTrial> load_unfinished(const std::string& dir, const StudyResults& stored,
                                             std::ostream& warn) {
  std::set<std::string> done;
  for (const TrialResult& t : stored.trials)
    if (t.status == "done") done.insert(t.trial_id);
  return load_unfinished(dir, done, warn);
}

std::vector<UnfinishedTrial> load_unfinished(const std::string& dir,
                                             const std::set<std::string>& done, std::ostream& warn) {
  std::vector<UnfinishedTrial> out;
  const fs::path root = fs::path(dir) / "checkpoints";
  std::error_code ec;
  if (!fs::is_directory(root, ec)) return out;
  std::vector<fs::path> dirs;
  for (const auto& e : fs::directory_iterator(root, ec))
    if (e.is_directory(ec)) dirs.push_back(e.path());
  std::sort(dirs.begin(), dirs.end());
  for (const fs::path& d : dirs) {
    const fs::path ckpt = d / "latest.ckpt", meta = d / "trial.json";
    if (!fs::exists(ckpt, ec) || done.count(d.filename().string())) continue;
    UnfinishedTrial u;
    u.checkpoint_path = ckpt.string();
    try {
      std::ifstream f(meta, std::ios::binary);
      if (!f) {
        warn << "erts: warning: " << ckpt.string()
             << ": no trial.json beside it (written by an older erts): not shown as unfinished\n";
        continue;
      }
      const nlohmann::json j = nlohmann::json::parse(f);
      TrialResult& t = u.trial;
      t.trial_id = j.at("trial_id").get<std::string>();
      t.cell_id = j.at("cell_id").get<std::string>();
      t.cell = j.at("cell").get<std::string>();
      t.factors = j.at("factors").get<std::map<std::string, std::string>>();
      t.seed = j.at("seed").get<std::uint64_t>();
      t.status = "unfinished";
      if (t.trial_id != d.filename().string())
        throw std::runtime_error("trial.json names trial " + t.trial_id + ", not its directory's");
      const nn::CheckpointReader r(ckpt.string());
      t.env_steps = r.read_int("runner/env_steps");
      if (r.has("runner/wall_s")) r.read("runner/wall_s", std::span<double>(&t.wall_s, 1));
      for (const std::string& n : r.names()) {
        if (n.rfind("log/", 0) != 0 || n.size() < 6 || n.compare(n.size() - 2, 2, "/x") != 0) continue;
        const std::string name = n.substr(4, n.size() - 6);
        Series& s = t.log.series(name);
        s.x.resize(r.size(n));
        r.read(n, std::span<double>(s.x));
        s.y.resize(r.size("log/" + name + "/y"));
        r.read("log/" + name + "/y", std::span<double>(s.y));
      }
    } catch (const std::exception& e) {
      warn << "erts: warning: " << ckpt.string() << ": not readable (" << e.what()
           << "): not shown as unfinished\n";
      continue;
    }
    u.written_utc = mtime_utc(ckpt);
    out.push_back(std::move(u));
  }
  return out;
}

}  // namespace erts::study
