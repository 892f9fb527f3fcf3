#include "reports/report.hpp"

#include <iostream>
#include <map>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "core/error.hpp"
#include "reports/csv.hpp"
#include "reports/effects.hpp"
#include "reports/format.hpp"
#include "reports/latex.hpp"
#include "reports/markdown.hpp"
#include "reports/metrics.hpp"
#include "reports/plots.hpp"
#include "reports/spec.hpp"
#include "reports/table.hpp"

namespace erts::reports {
namespace fs = std::filesystem;
namespace {

void write_file(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
  if (!f) throw std::runtime_error("cannot write " + p.string());
}

}  // namespace

std::size_t seeds_of(const StudyResults& r) {
  std::set<std::uint64_t> s;
  for (const auto& t : r.trials) s.insert(t.seed);
  return s.size();
}

namespace {

// As reports/markdown.cpp's cell(): user text cannot start emphasis, HTML or code.
std::string md_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '|': case '*': case '\\': case '`': o += '\\'; o += c; break;
      case '<': o += "&lt;"; break;
      case '\n': o += ' '; break;
      default: o += c;
    }
  }
  return o;
}

std::string file_slug(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (std::isalnum(static_cast<unsigned char>(c))) out += c;
    else if (!out.empty() && out.back() != '_') out += '_';
  }
  while (!out.empty() && out.back() == '_') out.pop_back();
  return out;
}

}  // namespace

std::string with_run_counts(std::string text, std::size_t seeds) {
  const std::string key = "{seeds}", n = std::to_string(seeds);
  for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + n.size()))
    text.replace(at, key.size(), n);
  return text;
}

static nlohmann::json with_run_counts(nlohmann::json j, std::size_t seeds) {
  if (j.is_string()) return with_run_counts(j.get<std::string>(), seeds);
  if (j.is_object() || j.is_array())
    for (auto& v : j) v = with_run_counts(v, seeds);
  return j;
}

namespace {

// The section on trials that have not finished (study/unfinished.hpp): each one's progress and
// metrics on its curves so far, the report's tables and learning curves over them, never mixed
// with the finished trials above.
void write_unfinished(const StudyResults& r, const ReportSpec& spec, const std::vector<Metric>& metrics,
                      const fs::path& plots_dir, std::ostringstream& md) {
  StudyResults so_far;
  so_far.study = r.study;
  so_far.title = (r.title.empty() ? r.study : r.title) + ", unfinished trials so far";
  so_far.cells = r.cells;
  for (const UnfinishedTrial& u : r.unfinished) {
    so_far.trials.push_back(u.trial);
    so_far.trials.back().status = "done";  // the metrics and bands read done trials only
  }
  md << "## Unfinished trials\n\n" << r.unfinished.size()
     << " trial(s) have not finished. What follows is computed from their latest checkpoints "
        "(`DIR/checkpoints/<trial>/latest.ckpt`): the curves so far, not final results, and "
        "none of it is in the tables above. `erts run` with the same manifest and `--out` "
        "resumes them from these checkpoints.\n\n";
  md << "| cell | seed | trial | env steps so far | episodes so far | checkpoint written | wall s so far |";
  for (const Metric& m : metrics) md << " " << md_escape(m.text()) << " |";
  md << "\n|:--|--:|:--|--:|--:|:--|--:|";
  for (std::size_t i = 0; i < metrics.size(); ++i) md << "--:|";
  md << "\n";
  for (const UnfinishedTrial& u : r.unfinished) {
    const TrialResult& t = u.trial;
    const Series* ep = t.log.find("return");
    if (!ep || ep->empty()) ep = t.log.find("length");
    md << "| " << md_escape(t.cell) << " | " << t.seed << " | `" << t.trial_id << "` | " << t.env_steps
       << " | " << (ep ? std::to_string(ep->y.size()) : std::string("n/a")) << " | "
       << md_escape(u.written_utc) << " | " << (t.wall_s > 0 ? fixed(t.wall_s, 1) : std::string("n/a"))
       << " |";
    for (const Metric& m : metrics) {
      const int digits = default_digits(m);  // as a table has it, but a final value to 1 place
      md << " " << fixed(evaluate(m, t.log), digits == 3 ? 1 : digits) << " |";
    }
    md << "\n";
  }
  md << "\n";
  for (const TableSpec& ts : spec.tables) {
    Table t = build_table(so_far, ts);
    t.title = (t.title.empty() ? t.name : t.title) + " (unfinished trials, so far)";
    md << markdown_table(t) << "\n";
  }
  for (const PlotSpec& p : spec.plots) {
    if (p.kind != PlotSpec::Kind::learning_curve) continue;
    PlotSpec q = p;
    q.name = "unfinished_" + p.name;
    if (!q.title.empty()) q.title += " (unfinished trials, so far)";
    for (const PlotOutput& o : write_plot(so_far, q, plots_dir.string())) {
      if (o.error.empty()) md << "![" << md_escape(o.title) << "](plots/" << o.png << ")\n\n";
      else md << "Plot `" << o.png << "` was not drawn: " << md_escape(o.error) << "\n\n";
    }
  }
}

}  // namespace

void write_report(const StudyResults& r, const std::string& dir) {
  ReportSpec spec;
  try {
    spec = parse_report_spec(r.metrics, with_run_counts(r.report, seeds_of(r)));
  } catch (const BadSpec& e) {
    throw BadInput(r.manifest_path.empty() ? std::string(e.what()) : r.manifest_path + ": " + e.what());
  }
  const fs::path root(dir), tables_dir = root / "tables", plots_dir = root / "plots";
  fs::create_directories(tables_dir);
  fs::create_directories(plots_dir);

  std::ostringstream md;
  int done = 0, failed = 0;
  double wall = 0;
  for (const TrialResult& t : r.trials) {
    (t.status == "done" ? done : failed) += 1;
    wall += t.wall_s;
  }
  // The study's title counts the seeds of unfinished trials too (what the run uses); a table's
  // title counts its finished trials' seeds.
  std::set<std::uint64_t> all_seeds;
  for (const TrialResult& t : r.trials) all_seeds.insert(t.seed);
  for (const UnfinishedTrial& u : r.unfinished) all_seeds.insert(u.trial.seed);
  md << "# " << md_escape(with_run_counts(r.title.empty() ? r.study : r.title, all_seeds.size())) << "\n\n";
  md << "Study `" << r.study << "`";
  if (!r.manifest_path.empty()) md << " from `" << r.manifest_path << "`";
  md << ": " << r.trials.size() << " trials, " << done << " finished, " << failed << " failed";
  if (!r.unfinished.empty()) md << ", " << r.unfinished.size() << " unfinished (checkpointed, below)";
  md << "; "
     << fixed(wall, 1) << " s of trial wall time. Computed from the result store alone "
     << "(`erts report DIR` regenerates this file).\n\n";
  if (!r.provenance.empty()) {
    md << "| provenance | |\n|:--|:--|\n";
    for (const auto& [k, v] : r.provenance) md << "| " << md_escape(k) << " | " << md_escape(v) << " |\n";
    md << "\n";
  }

  // Tables: computed once, then formatted three ways.
  if (!spec.tables.empty()) md << "## Tables\n\n";
  if (!spec.tables.empty() && r.trials.empty() && !r.unfinished.empty())
    md << "No trial has finished yet: the tables over the curves so far are under Unfinished "
          "trials below.\n\n";
  for (const TableSpec& ts : spec.tables) {
    if (r.trials.empty() && !r.unfinished.empty()) break;
    const Table t = build_table(r, ts);
    write_file(tables_dir / (t.name + ".tex"), latex_table(t));
    write_file(tables_dir / (t.name + ".csv"), summary_csv(t));
    md << markdown_table(t) << "\nFiles: [tables/" << t.name << ".tex](tables/" << t.name
       << ".tex) (LaTeX, booktabs), [tables/" << t.name << ".csv](tables/" << t.name
       << ".csv) (every statistic, exact).\n\n";
  }
  const std::vector<Metric> all_metrics = trials_csv_metrics(spec);
  write_file(tables_dir / "trials.csv", trials_csv(r.study, trial_metrics(r, all_metrics)));
  md << "Per-trial metric values: [tables/trials.csv](tables/trials.csv).\n\n";

  if (spec.effects) {
    md << "## Effects\n\n";
    const std::vector<EffectsResult> effects = analyse_study_effects(r, *spec.effects);
    write_file(tables_dir / "effects.csv", effects_csv(effects));
    for (std::size_t i = 0; i < effects.size(); ++i) {
      const EffectsResult& e = effects[i];
      const std::string stem = "effects_" + file_slug(e.metric);
      md << markdown_effects(e) << "\n";
      if (e.effects.empty()) continue;
      write_file(tables_dir / (stem + ".tex"), latex_effects(e));
      md << "Files: [tables/" << stem << ".tex](tables/" << stem << ".tex) (LaTeX, booktabs), "
         << "[tables/effects.csv](tables/effects.csv) (every metric's effects, exact).\n\n";
      const EffectsProblem p = effects_problem(r, spec.effects->metrics[i], nullptr, nullptr);
      for (const PlotOutput& o : write_effects_plots(e, p, spec.effects->interaction_plots, plots_dir.string(), stem)) {
        if (o.error.empty()) md << "![" << md_escape(o.title) << "](plots/" << o.png << ")\n\n";
        else md << "Plot `" << o.png << "` was not drawn: " << md_escape(o.error) << "\n\n";
      }
    }
    // Fractions of the study's own cells beside the whole design (reports/effects.hpp).
    std::string beside_csv;
    for (const FractionSpec& f : spec.effects->fractions) {
      md << "## Effects: the whole design beside " << md_escape(f.name) << "\n\n";
      std::vector<EffectsResult> part;
      try {
        part = analyse_study_effects(fraction_of(r, f), *spec.effects);
      } catch (const std::invalid_argument& ex) {
        md << "Not compared: " << md_escape(ex.what()) << "\n\n";
        continue;
      }
      for (std::size_t i = 0; i < effects.size() && i < part.size(); ++i)
        md << markdown_effects_beside(effects[i], part[i], f.name) << "\n";
      beside_csv += effects_beside_csv(effects, part, f.name, beside_csv.empty());
    }
    if (!beside_csv.empty()) {
      write_file(tables_dir / "effects_beside.csv", beside_csv);
      md << "Every comparison, exact: [tables/effects_beside.csv](tables/effects_beside.csv).\n\n";
    }
  }

  if (!spec.plots.empty()) {
    md << "## Plots\n\n";
    for (const PlotSpec& p : spec.plots)
      for (const PlotOutput& o : write_plot(r, p, plots_dir.string())) {
        if (o.error.empty()) md << "![" << md_escape(o.title) << "](plots/" << o.png << ")\n\n";
        else md << "Plot `" << o.png << "` was not drawn: " << md_escape(o.error) << "\n\n";
      }
  }

  if (!r.unfinished.empty()) write_unfinished(r, spec, all_metrics, plots_dir, md);

  // Cells whose trials are digest-identical to another cell's, seed for seed: the factor that
  // separates them had no effect on the run (a component that does nothing, or an override
  // the agent never reads). Shown only when found.
  {
    std::map<std::string, std::map<std::uint64_t, std::string>> by_cell;  // cell -> seed -> digest
    std::vector<std::string> order;
    for (const TrialResult* t : trials_in_design_order(r)) {
      if (t->status != "done") continue;
      if (!by_cell.count(t->cell)) order.push_back(t->cell);
      by_cell[t->cell][t->seed] = t->digest;
    }
    std::vector<std::string> lines;
    for (std::size_t i = 0; i < order.size(); ++i)
      for (std::size_t j = i + 1; j < order.size(); ++j) {
        const auto& a = by_cell[order[i]];
        const auto& b = by_cell[order[j]];
        std::size_t common = 0;
        bool same = true;
        for (const auto& [seed, d] : a) {
          auto it = b.find(seed);
          if (it == b.end()) continue;
          ++common;
          same = same && it->second == d;
        }
        if (common > 0 && same)
          lines.push_back("- **" + md_escape(order[i]) + "** and **" + md_escape(order[j]) +
                          "**: identical digests for all " + std::to_string(common) +
                          " common seeds");
      }
    if (!lines.empty()) {
      md << "## Cells that did not differ\n\nThese cells' trials are bit-identical seed for seed: "
            "whatever separates them had no effect on the run.\n\n";
      for (const auto& l : lines) md << l << "\n";
      md << "\n";
      std::cerr << "erts: warning: " << lines.size()
                << " pair(s) of cells are digest-identical seed for seed (see the report's "
                   "'Cells that did not differ')\n";
    }
  }

  md << "## Failures\n\n";
  if (failed == 0) {
    md << "None: all " << r.trials.size() << " trials finished.\n\n";
  } else {
    md << "| cell | seed | trial | reason |\n|:--|--:|:--|:--|\n";
    for (const TrialResult* t : trials_in_design_order(r))
      if (t->status != "done")
        md << "| " << md_escape(t->cell) << " | " << t->seed << " | `" << t->trial_id << "` | "
           << md_escape(t->error.empty() ? t->status : t->error) << " |\n";
    md << "\n";
  }

  md << "## Trials\n\n<details><summary>Per-trial wall time and throughput (" << r.trials.size()
     << " trials)</summary>\n\n| cell | seed | status | wall s | env steps | env steps/s | digest |\n"
     << "|:--|--:|:--|--:|--:|--:|:--|\n";
  for (const TrialResult* t : trials_in_design_order(r)) {
    const double sps = t->wall_s > 0 ? static_cast<double>(t->env_steps) / t->wall_s : 0;
    md << "| " << md_escape(t->cell) << " | " << t->seed << " | " << t->status << " | "
       << fixed(t->wall_s, 2) << " | " << t->env_steps << " | "
       << (t->wall_s > 0 ? fixed(sps, 0) : "n/a") << " | `" << t->digest << "` |\n";
  }
  md << "\n</details>\n";
  write_file(root / "report.md", md.str());
}

}  // namespace erts::reports
