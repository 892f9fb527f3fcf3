// The Table model: every number a table shows, computed once from the results (metrics per
// trial -> statistics per row and column). Emitters (markdown, latex, csv) only format it.
//
// Rows and groups: `rows: cell` gives one row per design cell (labels in design order);
// `rows: F` one row per level of F, where F is a factor name or, failing that, a dotted path
// into the trial's resolved config (`temperature.type`, `env.id`); levels keep the order in
// which they first appear in design order. `group_by: G` repeats every column once per level
// of G (Table 3: rows = strategy, column groups = env), each (row, group) entry taking the
// trials of both. `where:` and `cells:` restrict the trials first.
//
// Best in bold, per column (and group), in the column's direction: among rows whose every seed
// reached (mean defined), the best mean; when no row has a mean, the best median (+inf last).
// Ties are all bold. A column with direction none has no best.
//
// Paper fit (the paper ran one seed): when all our seeds reached, inside iff
// ci_lo <= paper <= ci_hi (a paper "never", +inf, is then outside); when none reached, inside
// iff the paper says never; when only some reached there is no CI: unknown.
#pragma once
#include <string>
#include <vector>

#include "core/results.hpp"
#include "reports/spec.hpp"
#include "reports/stats.hpp"

namespace erts::reports {

enum class PaperFit { none, inside, outside, unknown };  // none: no paper value

struct Entry {
  Summary s;
  bool has_paper = false;
  double paper = 0;          // may be +inf ("never")
  PaperFit fit = PaperFit::none;
  bool best = false;
  double p_improvement = 0;  // P(this row better than the baseline); NaN when not applicable
};

struct Column {
  std::string group;  // "" unless the table is grouped
  std::string key;    // canonical metric text
  std::string label;
  Better better = Better::none;
  int digits = 1;
  bool has_paper = false;  // some row has a paper value here
};

struct Row {
  std::string label;
  int trials = 0;  // trials in this row (all groups)
  int failed = 0;  // of which failed
};

struct Table {
  std::string name, title, row_header, baseline;
  std::vector<std::string> groups;  // column groups in order ({} when ungrouped)
  std::vector<Column> columns;      // group-major: every metric of group 0, then group 1, ...
  std::vector<Row> rows;
  std::vector<std::vector<Entry>> entries;  // [row][column]
  std::vector<std::string> notes;           // e.g. a baseline or paper row that matches no row
  std::vector<std::string> failures;        // "cell seed S: reason", in design order
  bool any_paper() const;
  bool any_p_improvement() const;
};

// The level of `key` for a trial: its factor, else the config value at the dotted path, else
// the cell label when key is "cell" (or "variant" without such a factor); "" when absent.
std::string level_of(const TrialResult& t, const std::string& key);

// Trials in design order (r.cells order, then seed), skipping nothing.
std::vector<const TrialResult*> trials_in_design_order(const StudyResults& r);

Table build_table(const StudyResults& r, const TableSpec& spec);

// One trial's metric value (NaN for a failed trial) for every key, in the given order.
struct TrialMetric {
  const TrialResult* trial;
  std::string metric;
  double value;
};
std::vector<TrialMetric> trial_metrics(const StudyResults& r, const std::vector<Metric>& metrics);

}  // namespace erts::reports
