// The parsed manifest `metrics:` and `report:` sections (their format is documented at the
// top of reports/report.hpp). Parsing validates everything that can be checked without the
// results; an error names the JSON path of the offending node ("report.tables[0].columns[2]").
#pragma once
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "reports/effects.hpp"
#include "reports/metrics.hpp"

namespace erts::reports {

struct BadSpec : std::invalid_argument {
  BadSpec(const std::string& path, const std::string& what)
      : std::invalid_argument(path + ": " + what), path(path) {}
  std::string path;
};

struct ColumnSpec {
  Metric metric;
  std::string key;    // metric.text()
  std::string label;  // header; default: the metric text
  Better better = Better::none;
  int digits = 1;     // decimals printed
};

struct TableSpec {
  std::string name;        // file stem: tables/<name>.tex, tables/<name>.csv
  std::string title;
  std::string rows = "cell";    // "cell" (the cell label), a factor name or a config path
  std::string row_header;       // first column's header; default "Cell" or the rows key
  std::string group_by;         // "" or a factor name / config path: one column group per level
  std::vector<std::string> cells;            // when non-empty: only these cells, in this order
  std::map<std::string, std::string> where;  // keep trials whose factor/config path == level
  std::vector<ColumnSpec> columns;
  std::string baseline;         // row label for the probability of improvement ("" = none)
  // Paper values: {row: {metric: v}} or, for grouped tables, {group: {row: {metric: v}}};
  // metric keys are canonical; v is a number, "never" (+inf) or null.
  nlohmann::json paper = nlohmann::json::object();
};

// Decimal places a table prints a metric with unless its column says: 0 for step and episode
// counts, 2 for fractions, 3 for a final value, else 1.
int default_digits(const Metric& m);

struct PlotSpec {
  enum class Kind { learning_curve, trace, sweep };
  Kind kind = Kind::learning_curve;
  std::string name;      // file stem: plots/<name>.png
  std::string title;     // default from the kind and curve
  std::string curve;     // learning_curve, trace: the curve drawn (trace: top panel)
  std::string beside;    // trace: bottom-panel curve (default "signal"; "" for none)
  std::string xlabel;    // default "env steps", or "iteration" for a grpo agent ("episodes" with x_episodes)
  // learning_curve, trace: x is the point's index (the episode, for a per-episode curve), the
  // seeds' values averaged in 200 equal bins, instead of the logged x (env steps).
  bool x_episodes = false;
  std::string ylabel;    // default: the curve name
  std::string split;     // one PNG per level of this factor / config path ("" = one PNG)
  std::vector<std::string> cells;  // learning_curve, trace: only these cells (default all)
  std::map<std::string, std::string> where;  // only trials whose factor/config path == level
  // sweep: metric (per trial) against a numeric factor / config path
  std::optional<Metric> metric;
  std::string param;
  bool log_x = false;
  std::optional<double> marker;          // vertical line at this x
  std::optional<Metric> marker_metric;   // or at the median of this metric over the trials
};

struct ReportSpec {
  std::vector<Metric> metrics;  // manifest `metrics:` (canonical order of trials.csv)
  std::string baseline;         // report-level default for every table
  std::vector<TableSpec> tables;
  std::vector<PlotSpec> plots;
  std::optional<EffectsSpec> effects;  // `report: effects:` (reports/effects.hpp)
};

// Throws BadSpec. `metrics` is a list of strings (or null); `report` an object (or null).
// Without `tables`: one table "results" with every metric as a column. Without `plots`:
// learning_curve(eval_return) and trace(tau) (`plots: []` for none).
ReportSpec parse_report_spec(const nlohmann::json& metrics, const nlohmann::json& report);

// The per-trial metrics of tables/trials.csv, in its order: the manifest's `metrics:`, then
// every table column's metric not among them.
std::vector<Metric> trials_csv_metrics(const ReportSpec& spec);

// nullopt when parse_report_spec would succeed, else its message ("report.tables[0]...: ...").
std::optional<std::string> validate_report_spec(const nlohmann::json& metrics,
                                                const nlohmann::json& report);

}  // namespace erts::reports
