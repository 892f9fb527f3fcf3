#include "reports/curves.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include "reports/stats.hpp"
#include "reports/table.hpp"

namespace erts::reports {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<double> binned(const Series& s, const std::vector<double>& grid) {
  std::vector<double> sum(grid.size(), 0), out(grid.size(), kNaN);
  std::vector<int> cnt(grid.size(), 0);
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    auto it = std::lower_bound(grid.begin(), grid.end(), s.x[i]);  // first g_k >= x
    if (it == grid.end()) continue;
    const auto k = static_cast<std::size_t>(it - grid.begin());
    sum[k] += s.y[i];
    cnt[k] += 1;
  }
  for (std::size_t k = 0; k < grid.size(); ++k)
    if (cnt[k] > 0) out[k] = sum[k] / cnt[k];
  return out;
}

Band band_of(const std::string& label, const std::vector<const TrialResult*>& cell_trials,
             const std::string& curve, bool by_index) {
  std::vector<const Series*> runs;
  std::vector<Series> indexed;  // by_index: the runs with x = 1, 2, ..., n
  indexed.reserve(cell_trials.size());
  const Series* eval = nullptr;
  for (const TrialResult* t : cell_trials) {
    if (t->status != "done") continue;
    const Series* s = t->log.find(curve);
    if (s && !s->empty()) {
      if (by_index) {
        indexed.push_back(*s);
        for (std::size_t i = 0; i < s->x.size(); ++i) indexed.back().x[i] = static_cast<double>(i + 1);
        s = &indexed.back();
      }
      runs.push_back(s);
    }
    if (!eval) {
      const Series* e = t->log.find("eval_return");
      if (e && !e->empty()) eval = e;
    }
  }
  Band b;
  b.label = label;
  if (runs.empty()) return b;
  const bool same_x = !by_index &&
                      std::all_of(runs.begin(), runs.end(), [&](const Series* s) { return s->x == runs[0]->x; });
  std::vector<double> grid;
  if (by_index) {
    std::size_t longest = 0;
    for (const Series* s : runs) longest = std::max(longest, s->x.size());
    const int bins = static_cast<int>(std::min<std::size_t>(200, longest));
    for (int k = 1; k <= bins; ++k) grid.push_back(static_cast<double>(longest) * k / bins);
  } else if (same_x) {
    grid = runs[0]->x;
  } else if (eval) {
    grid = eval->x;
  } else {
    double hi = 0;
    for (const Series* s : runs) hi = std::max(hi, *std::max_element(s->x.begin(), s->x.end()));
    for (int k = 1; k <= 50; ++k) grid.push_back(hi * k / 50.0);
  }
  std::vector<std::vector<double>> per_seed;
  for (const Series* s : runs) per_seed.push_back(same_x ? s->y : binned(*s, grid));
  for (std::size_t k = 0; k < grid.size(); ++k) {
    std::vector<double> v;
    for (const auto& ys : per_seed)
      if (!std::isnan(ys[k])) v.push_back(ys[k]);
    if (v.empty()) continue;
    const Interval ci = bootstrap_ci(v);
    b.x.push_back(grid[k]);
    b.mean.push_back(mean(v));
    b.lo.push_back(ci.lo);
    b.hi.push_back(ci.hi);
    b.seeds.push_back(static_cast<int>(v.size()));
  }
  return b;
}

}  // namespace

std::vector<Band> curve_bands(const std::vector<const TrialResult*>& trials, const std::string& curve,
                              bool by_index) {
  std::vector<std::string> labels;
  for (const TrialResult* t : trials)
    if (std::find(labels.begin(), labels.end(), t->cell) == labels.end()) labels.push_back(t->cell);
  std::vector<Band> out;
  for (const std::string& l : labels) {
    std::vector<const TrialResult*> mine;
    for (const TrialResult* t : trials)
      if (t->cell == l) mine.push_back(t);
    Band b = band_of(l, mine, curve, by_index);
    if (!b.x.empty()) out.push_back(std::move(b));
  }
  return out;
}

std::vector<SweepPoint> sweep_points(const std::vector<const TrialResult*>& trials, const Metric& m,
                                     const std::string& param) {
  std::map<double, std::vector<double>> by_level;
  for (const TrialResult* t : trials) {
    const std::string level = level_of(*t, param);
    double x = 0;
    auto r = std::from_chars(level.data(), level.data() + level.size(), x);
    if (level.empty() || r.ec != std::errc() || r.ptr != level.data() + level.size())
      throw std::invalid_argument("sweep parameter '" + param + "' of cell '" + t->cell +
                                  "' is not a number: '" + level + "'");
    by_level[x].push_back(t->status == "done" ? evaluate(m, t->log) : kNaN);
  }
  std::vector<SweepPoint> out;
  for (const auto& [x, values] : by_level) {
    const Summary s = summarize(values);
    out.push_back({x, s.n, s.reached, s.mean, s.ci_lo, s.ci_hi, s.median});
  }
  return out;
}

}  // namespace erts::reports
