// See verify_report.hpp. The report is read as reports/markdown.cpp writes it: a table cell's
// '|', '*', '\' and '`' escaped with a backslash and '<' as "&lt;"; tables/trials.csv as
// reports/csv.cpp writes it (RFC 4180 quoting).
#include "study/verify_report.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <utility>

#include "core/error.hpp"
#include "study/canonical.hpp"
#include "study/manifest.hpp"
#include "study/scheduler.hpp"

namespace erts::study {
namespace {

namespace fs = std::filesystem;

// The cells of one Markdown table row, unescaped ("| a | b\|c |" -> {"a", "b|c"}).
std::vector<std::string> md_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cur;
  bool open = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (c == '\\' && i + 1 < line.size()) {
      cur += line[++i];
    } else if (c == '|') {
      if (open) cells.push_back(cur);
      open = true;
      cur.clear();
    } else if (line.compare(i, 4, "&lt;") == 0) {
      cur += '<';
      i += 3;
    } else {
      cur += c;
    }
  }
  for (auto& s : cells) {
    const auto b = s.find_first_not_of(' '), e = s.find_last_not_of(' ');
    s = b == std::string::npos ? "" : s.substr(b, e - b + 1);
  }
  return cells;
}

// One CSV record's fields (RFC 4180: a quoted field may hold commas and doubled quotes).
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        out.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        out.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

std::string strip_backticks(std::string s) {
  s.erase(std::remove(s.begin(), s.end(), '`'), s.end());
  return s;
}

// The manifest a report names, found beside the report's folder or above it (the report sits
// somewhere under the repository whose manifests/ it names).
fs::path find_manifest(const fs::path& report, const std::string& rel) {
  for (fs::path dir = fs::absolute(report).parent_path(); !dir.empty(); dir = dir.parent_path()) {
    if (fs::exists(dir / rel)) return dir / rel;
    if (dir == dir.root_path()) break;
  }
  throw BadInput(report.string() + ": names manifest " + rel +
                 ", which is in none of the folders above it");
}

// A report's first line: "Study `NAME` from `MANIFEST`..." (or "Suite ...").
struct ReportHeader {
  bool suite = false;
  std::string name, manifest;
};
std::optional<ReportHeader> report_header(const std::string& line) {
  ReportHeader h;
  std::size_t i = 0;
  if (line.rfind("Study `", 0) == 0) {
    i = 7;
  } else if (line.rfind("Suite `", 0) == 0) {
    h.suite = true;
    i = 7;
  } else {
    return std::nullopt;
  }
  const std::size_t name_end = line.find('`', i);
  if (name_end == std::string::npos || line.compare(name_end, 8, "` from `") != 0)
    return std::nullopt;
  const std::size_t m = name_end + 8, manifest_end = line.find('`', m);
  if (manifest_end == std::string::npos) return std::nullopt;
  h.name = line.substr(i, name_end - i);
  h.manifest = line.substr(m, manifest_end - m);
  return h;
}

}  // namespace

ReportContents read_report(const std::string& report_path) {
  std::ifstream in(report_path);
  if (!in) throw BadInput(report_path + ": cannot read the report");
  ReportContents r;
  std::string line;
  int line_no = 0;
  bool in_trials = false;
  std::vector<std::string> columns;
  while (std::getline(in, line)) {
    ++line_no;
    if (r.manifest.empty()) {
      if (const auto h = report_header(line)) {
        if (h->suite)
          throw BadInput(report_path + ":" + std::to_string(line_no) + ": the report of suite `" +
                         h->name +
                         "`, whose trials are in its studies' reports: verify each of those");
        r.study = h->name;
        r.manifest = h->manifest;
        continue;
      }
    }
    if (line.rfind("| cell | seed | status |", 0) == 0) {
      in_trials = true;
      columns = md_cells(line);
      continue;
    }
    if (!in_trials) continue;
    if (line.rfind("|:", 0) == 0) continue;
    if (line.empty() || line[0] != '|') {
      in_trials = false;
      continue;
    }
    const auto cells = md_cells(line);
    if (cells.size() != columns.size())
      throw BadInput(report_path + ":" + std::to_string(line_no) + ": a trials row of " +
                     std::to_string(cells.size()) + " cells under a header of " +
                     std::to_string(columns.size()));
    ReportTrial t;
    for (std::size_t i = 0; i < columns.size(); ++i) {
      const std::string& c = columns[i];
      try {
        if (c == "cell") t.cell = cells[i];
        else if (c == "seed") t.seed = std::stoull(cells[i]);
        else if (c == "status") t.status = cells[i];
        else if (c == "wall s") t.wall_s = std::stod(cells[i]);
        else if (c == "digest") t.digest = strip_backticks(cells[i]);
      } catch (const std::exception&) {
        throw BadInput(report_path + ":" + std::to_string(line_no) + ": column '" + c +
                       "' holds '" + cells[i] + "', expected a number");
      }
    }
    r.trials.push_back(std::move(t));
  }
  if (r.manifest.empty())
    throw BadInput(report_path + ": no line 'Study `NAME` from `MANIFEST`': not a report erts wrote");

  // The trial ids, from tables/trials.csv (one row per trial and metric).
  std::ifstream csv(fs::path(report_path).parent_path() / "tables" / "trials.csv");
  if (csv && std::getline(csv, line)) {
    const auto head = csv_fields(line);
    auto col = [&](const std::string& name) {
      return static_cast<std::size_t>(std::find(head.begin(), head.end(), name) - head.begin());
    };
    const std::size_t c_id = col("trial_id"), c_cell = col("cell"), c_seed = col("seed");
    std::map<std::pair<std::string, std::string>, std::string> ids;
    while (std::getline(csv, line)) {
      const auto f = csv_fields(line);
      if (std::max({c_id, c_cell, c_seed}) < f.size()) ids[{f[c_cell], f[c_seed]}] = f[c_id];
    }
    for (auto& t : r.trials)
      if (auto it = ids.find({t.cell, std::to_string(t.seed)}); it != ids.end())
        t.trial_id = it->second;
  }
  return r;
}

ReportVerifySummary verify_report(const std::string& report_path, std::size_t k,
                                  double max_trial_s, const Registries& reg, int jobs,
                                  std::ostream& out) {
  const ReportContents rep = read_report(report_path);
  ReportVerifySummary sum;
  sum.listed = rep.trials.size();
  sum.manifest_path = find_manifest(report_path, rep.manifest).string();

  std::vector<const ReportTrial*> eligible;
  for (const auto& t : rep.trials)
    if (t.status == "done" && (max_trial_s <= 0 || t.wall_s <= max_trial_s))
      eligible.push_back(&t);
  sum.eligible = eligible.size();
  std::vector<const ReportTrial*> pick;
  if (k == 0 || k >= eligible.size())
    pick = eligible;
  else
    for (std::size_t i = 0; i < k; ++i) pick.push_back(eligible[i * eligible.size() / k]);
  if (pick.empty()) return sum;

  // The manifest as it is now, with enough seeds for every picked trial.
  std::uint64_t max_seed = 0;
  for (const auto* t : pick) max_seed = std::max(max_seed, t->seed);
  StudySpec spec = load_study(sum.manifest_path, {}, std::nullopt, *reg.components, *reg.envs);
  if (std::find(spec.seeds.begin(), spec.seeds.end(), max_seed) == spec.seeds.end())
    spec = load_study(sum.manifest_path, {}, static_cast<int>(max_seed + 1), *reg.components,
                      *reg.envs);
  std::map<std::string, const Cell*> cells;
  for (const auto& c : spec.cells) cells[c.label] = &c;

  std::vector<Trial> trials;
  for (const auto* t : pick) {
    const auto it = cells.find(t->cell);
    if (it == cells.end())
      throw BadInput(report_path + ": cell '" + t->cell + "' is not a cell of " +
                     sum.manifest_path + " as it is now (regenerate the report)");
    trials.push_back({trial_id(it->second->id, t->seed), it->second, t->seed});
  }
  rerun_trials(trials, spec.eval, reg, jobs, [&](std::size_t j, TrialResult r) {
        const ReportTrial& want = *pick[j];
        ++sum.checked;
        const bool same_id = want.trial_id.empty() || want.trial_id == trials[j].id;
        if (!same_id) ++sum.id_changed;
        const std::string what = want.cell + " seed " + std::to_string(want.seed);
        const std::string note =
            same_id ? "" : " (trial id " + want.trial_id + " in the report, " + trials[j].id + " now)";
        if (r.status != "done") {
          sum.mismatches.push_back(what + ": report " + want.digest + ", now failed: " + r.error);
          out << "DIFFERS " << what << ": now failed: " << r.error << "\n";
        } else if (r.digest != want.digest) {
          sum.mismatches.push_back(what + ": report " + want.digest + ", now " + r.digest + note);
          out << "DIFFERS " << what << ": report " << want.digest << ", now " << r.digest << note
              << "\n";
        } else {
          out << "ok      " << what << " " << r.digest << note << "\n";
        }
        out.flush();
  });
  return sum;
}

}  // namespace erts::study
