// The report of a study, computed from its stored results alone (no training):
//   DIR/report.md          title, provenance, every table, links, plots, failures, per-trial
//                          wall time and env steps/s
//   DIR/tables/<t>.tex     booktabs, one table each      DIR/tables/<t>.csv  per-entry summary
//   DIR/tables/trials.csv  one row per trial x metric
//   DIR/plots/<p>.png      with the .dat and .gp that drew it
//
// Manifest sections (passed through as JSON by the manifest loader; checked up front by
// validate_report_spec, which names the JSON path of a bad node):
//
//   metrics: [peak(eval_return), steps_to(eval_return > 200), final(tau)]
//       Per-trial metrics (reports/metrics.hpp defines the expressions): the rows of
//       tables/trials.csv and the default columns of a table.
//   report:
//     baseline: VDBE-Softmax        # optional: P(improvement) of every row over this row
//     tables:                       # optional: default one table "results" of all metrics
//       - name: table1              # file stem (default table1, table2, ...)
//         title: "CartPole-v1 (10,000 steps)"   # "{seeds}" becomes the run's seed count
//         rows: cell                # cell (default) | a factor name | a config path (env.id)
//         row_header: Strategy      # first column's header (default "Cell" or the rows key)
//         group_by: env             # optional: repeat the columns once per level (Table 3)
//         where: {env: CartPole-v1} # optional: only trials at these levels
//         cells: [..]               # optional: only these cells, in this order
//         baseline: Anneal          # optional: overrides report.baseline for this table
//         columns:                  # metrics; a string or {metric, label, better, digits}
//           - {metric: peak(eval_return), label: Peak reward}
//           - {metric: steps_to(eval_return > 200), label: Steps to > 200}
//           - {metric: final(tau), label: Final tau, digits: 3}
//         paper:                    # the paper's single-seed numbers (or at report level)
//           "Fixed tau=0.1": {peak(eval_return): 289.2, steps_to(eval_return > 200): 7000}
//           "Anneal 3.0 -> 0.2": {steps_to(eval_return > -100): never}
//     paper: {...}                  # default `paper` of every table that has none
//     plots:                        # optional; without the key: learning_curve(eval_return)
//       - learning_curve(eval_return)          # and trace(tau); `plots: []` draws none
//       - trace(tau)                # tau on top, the signal d below ({beside: signal})
//       - sweep(peak(eval_return), kappa)
//       - {type: sweep, metric: "steps_to(eval_return > 200)", param: temperature.kappa,
//          log_x: true, split: env.id, marker: "mean_last(10, signal)", name: kappa_steps}
//     effects: {metrics: [final(tau)], order: 2, ci: auto}   # optional: factorial effects,
//                                   # interactions and aliasing (format: reports/effects.hpp);
//                                   # tables/effects.csv, tables/effects_<metric>.tex, plots
//     (every plot object takes: type, name, title, curve, beside, xlabel, ylabel, split,
//      cells; sweep: metric, param, log_x, marker — a number or a metric whose median over
//      the plotted trials is marked)
//
// Paper values are keyed by row label and canonical metric text (spacing and number
// spelling do not matter: "steps_to(eval_return>2e2)" is the same key). For a table with
// `group_by`, `paper` adds the group level first: {CartPole-v1: {"Fixed tau=1.0": {...}}}.
//
// Tables with two envs side by side (the paper's Table 3): rows = the strategy factor,
// group_by = the env factor (or config path env.id), so each row holds one strategy and each
// column group one env. A variants design without factors can instead give each env its own
// table with `cells:` or `where: {env.id: ...}`.
#pragma once
#include <string>

#include "core/results.hpp"

namespace erts::reports {

// Throws erts::BadInput when the metrics or report spec is malformed (message: JSON path).
// A missing curve, an unknown baseline or a failed plot is reported inside report.md, not
// thrown: a report of a partly failed study is still a report.
void write_report(const StudyResults& r, const std::string& dir);

// The number of distinct seeds among the stored trials: what "{seeds}" in a title (the
// study's, a table's or a plot's) becomes, so that a title says how many seeds the run used.
std::size_t seeds_of(const StudyResults& r);
// `text` with every "{seeds}" replaced by `seeds`.
std::string with_run_counts(std::string text, std::size_t seeds);

}  // namespace erts::reports

namespace erts {
using reports::write_report;
}
