#include "reports/table.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <set>

namespace erts::reports {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string json_level(const nlohmann::json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_integer()) return v.dump();
  if (v.is_number()) {
    char buf[64];
    auto r = std::to_chars(buf, buf + sizeof buf, v.get<double>());
    return std::string(buf, r.ptr);
  }
  return v.dump();
}

void add_unique(std::vector<std::string>& v, const std::string& s) {
  if (std::find(v.begin(), v.end(), s) == v.end()) v.push_back(s);
}

bool done(const TrialResult& t) { return t.status == "done"; }

// Rank key for "best": smaller is better.
double badness(const Summary& s, Better b) {
  return b == Better::higher ? -s.mean : s.mean;
}

}  // namespace

bool Table::any_paper() const {
  return std::any_of(columns.begin(), columns.end(), [](const Column& c) { return c.has_paper; });
}

bool Table::any_p_improvement() const {
  for (const auto& row : entries)
    for (const auto& e : row)
      if (!std::isnan(e.p_improvement)) return true;
  return false;
}

std::string level_of(const TrialResult& t, const std::string& key) {
  if (key == "cell") return t.cell;
  if (auto it = t.factors.find(key); it != t.factors.end()) return it->second;
  const nlohmann::json* node = &t.config;
  std::size_t b = 0;
  while (node && b <= key.size()) {
    const std::size_t e = std::min(key.find('.', b), key.size());
    const std::string part = key.substr(b, e - b);
    node = node->is_object() && node->contains(part) ? &node->at(part) : nullptr;
    b = e + 1;
  }
  if (node && !node->is_object() && !node->is_array() && !node->is_null()) return json_level(*node);
  if (key == "variant") return t.cell;
  return "";
}

std::vector<const TrialResult*> trials_in_design_order(const StudyResults& r) {
  std::vector<const TrialResult*> out;
  for (const auto& t : r.trials) out.push_back(&t);
  auto rank = [&](const TrialResult* t) {
    auto it = std::find(r.cells.begin(), r.cells.end(), t->cell);
    return static_cast<std::size_t>(it - r.cells.begin());
  };
  std::stable_sort(out.begin(), out.end(), [&](const TrialResult* a, const TrialResult* b) {
    const auto ra = rank(a), rb = rank(b);
    return ra != rb ? ra < rb : a->seed < b->seed;
  });
  return out;
}

Table build_table(const StudyResults& r, const TableSpec& spec) {
  Table t;
  t.name = spec.name;
  t.title = spec.title;
  t.row_header = spec.row_header;
  t.baseline = spec.baseline;

  // 1. The table's trials, in design order.
  std::vector<const TrialResult*> trials;
  for (const TrialResult* tr : trials_in_design_order(r)) {
    if (!spec.cells.empty() &&
        std::find(spec.cells.begin(), spec.cells.end(), tr->cell) == spec.cells.end())
      continue;
    bool keep = true;
    for (const auto& [k, level] : spec.where) keep = keep && level_of(*tr, k) == level;
    if (keep) trials.push_back(tr);
  }

  // 2. Row and group levels.
  std::vector<std::string> row_labels;
  if (spec.rows == "cell" && !spec.cells.empty()) {
    for (const auto& c : spec.cells) add_unique(row_labels, c);
  } else {
    if (spec.rows == "cell" && spec.where.empty())  // a cell without trials still gets its row
      for (const std::string& c : r.cells) add_unique(row_labels, c);
    for (const TrialResult* tr : trials) add_unique(row_labels, level_of(*tr, spec.rows));
  }
  const bool grouped = !spec.group_by.empty();
  if (grouped)
    for (const TrialResult* tr : trials) add_unique(t.groups, level_of(*tr, spec.group_by));
  const std::vector<std::string> groups = grouped ? t.groups : std::vector<std::string>{""};

  for (const auto& g : groups)
    for (const auto& c : spec.columns)
      t.columns.push_back({g, c.key, c.label, c.better, c.digits, false});

  // 3. Metric values per (row, group, metric) and their summaries.
  const std::size_t nm = spec.columns.size();
  std::vector<std::vector<std::vector<double>>> values(
      row_labels.size(), std::vector<std::vector<double>>(t.columns.size()));
  for (const auto& label : row_labels) t.rows.push_back({label, 0, 0});
  for (const TrialResult* tr : trials) {
    const std::size_t ri = static_cast<std::size_t>(
        std::find(row_labels.begin(), row_labels.end(), level_of(*tr, spec.rows)) - row_labels.begin());
    const std::size_t gi = grouped ? static_cast<std::size_t>(
        std::find(groups.begin(), groups.end(), level_of(*tr, spec.group_by)) - groups.begin()) : 0;
    t.rows[ri].trials += 1;
    if (!done(*tr)) {
      t.rows[ri].failed += 1;
      t.failures.push_back(tr->cell + " (seed " + std::to_string(tr->seed) + "): " +
                           (tr->error.empty() ? tr->status : tr->error));
    }
    for (std::size_t mi = 0; mi < nm; ++mi)
      values[ri][gi * nm + mi].push_back(done(*tr) ? evaluate(spec.columns[mi].metric, tr->log) : kNaN);
  }
  t.entries.assign(row_labels.size(), std::vector<Entry>(t.columns.size()));
  for (std::size_t ri = 0; ri < row_labels.size(); ++ri)
    for (std::size_t ci = 0; ci < t.columns.size(); ++ci) t.entries[ri][ci].s = summarize(values[ri][ci]);

  // 4. Paper values and whether they lie inside our CI.
  std::set<std::string> paper_rows_used;
  for (std::size_t ri = 0; ri < row_labels.size(); ++ri)
    for (std::size_t ci = 0; ci < t.columns.size(); ++ci) {
      const Column& col = t.columns[ci];
      const nlohmann::json* node = &spec.paper;
      if (grouped) node = node->is_object() && node->contains(col.group) ? &node->at(col.group) : nullptr;
      node = node && node->is_object() && node->contains(row_labels[ri]) ? &node->at(row_labels[ri]) : nullptr;
      if (node) paper_rows_used.insert(row_labels[ri]);
      node = node && node->is_object() && node->contains(col.key) ? &node->at(col.key) : nullptr;
      if (!node || node->is_null()) continue;
      Entry& e = t.entries[ri][ci];
      e.has_paper = true;
      e.paper = node->is_number() ? node->get<double>() : kInf;
      t.columns[ci].has_paper = true;
      if (e.s.n == 0 || (e.s.reached > 0 && !e.s.all_reached())) e.fit = PaperFit::unknown;
      else if (e.s.reached == 0) e.fit = std::isinf(e.paper) ? PaperFit::inside : PaperFit::outside;
      else {
        // The paper prints its numbers rounded (Table 1's final tau to 3 decimals, peaks to 1),
        // so a paper value within half a unit of the column's last printed digit of our CI is
        // inside: an anneal that ends at 0.2925 matches the printed 0.293. The relative 1e-9
        // covers summation rounding (a mean of ten 0.1s is 0.1 + 1 ulp).
        const double eps =
            std::max(0.5 * std::pow(10.0, -col.digits),
                     1e-9 * std::max({1.0, std::fabs(e.s.ci_lo), std::fabs(e.s.ci_hi)}));
        e.fit = e.s.ci_lo - eps <= e.paper && e.paper <= e.s.ci_hi + eps ? PaperFit::inside : PaperFit::outside;
      }
    }
  auto note_unused = [&](const nlohmann::json& rows, const std::string& where) {
    for (auto it = rows.begin(); it != rows.end(); ++it)
      if (!paper_rows_used.count(it.key()))
        t.notes.push_back("paper values for '" + it.key() + "'" + where + " match no row of this table");
  };
  if (grouped) {
    for (auto g = spec.paper.begin(); g != spec.paper.end(); ++g) {
      if (std::find(groups.begin(), groups.end(), g.key()) == groups.end())
        t.notes.push_back("paper values for group '" + g.key() + "' match no column group");
      else if (g->is_object()) note_unused(*g, " (group " + g.key() + ")");
    }
  } else {
    note_unused(spec.paper, "");
  }

  // 5. Best per column.
  for (std::size_t ci = 0; ci < t.columns.size(); ++ci) {
    const Better b = t.columns[ci].better;
    if (b == Better::none) continue;
    bool any_mean = false;
    for (const auto& row : t.entries) any_mean = any_mean || row[ci].s.all_reached();
    double best = kInf;
    auto key = [&](const Summary& s) {
      if (any_mean) return s.all_reached() ? badness(s, b) : kInf;
      if (s.n == 0) return kInf;
      return b == Better::higher ? -s.median : s.median;  // a median of +inf ranks last
    };
    for (const auto& row : t.entries) best = std::min(best, key(row[ci].s));
    if (std::isinf(best)) continue;
    // A column where every row ties (all zeros, say) has no best row: nothing is bolded.
    std::size_t ranked = 0, at_best = 0;
    for (const auto& row : t.entries) {
      const double k = key(row[ci].s);
      if (std::isinf(k)) continue;
      ++ranked;
      at_best += k == best;
    }
    if (ranked > 1 && at_best == ranked) continue;
    for (auto& row : t.entries) row[ci].best = key(row[ci].s) == best;
  }

  // 6. Probability of improvement over the baseline row, in the same group.
  const auto base = std::find(row_labels.begin(), row_labels.end(), spec.baseline);
  if (!spec.baseline.empty() && base == row_labels.end())
    t.notes.push_back("baseline '" + spec.baseline + "' is not a row of this table");
  const std::size_t bi = static_cast<std::size_t>(base - row_labels.begin());
  for (std::size_t ri = 0; ri < row_labels.size(); ++ri)
    for (std::size_t ci = 0; ci < t.columns.size(); ++ci) {
      Entry& e = t.entries[ri][ci];
      e.p_improvement = kNaN;
      if (base != row_labels.end() && ri != bi)
        e.p_improvement = probability_of_improvement(values[ri][ci], values[bi][ci], t.columns[ci].better);
    }
  return t;
}

std::vector<TrialMetric> trial_metrics(const StudyResults& r, const std::vector<Metric>& metrics) {
  std::vector<TrialMetric> out;
  for (const TrialResult* tr : trials_in_design_order(r))
    for (const Metric& m : metrics)
      out.push_back({tr, m.text(), done(*tr) ? evaluate(m, tr->log) : kNaN});
  return out;
}

}  // namespace erts::reports
