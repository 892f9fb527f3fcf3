// Plot data, computed once (statistics), before reports/plots.cpp formats it for gnuplot.
//
// A learning curve of one cell: every seed's curve is put on a common grid, then the grid
// point's mean across seeds and the 95% percentile-bootstrap CI of that mean (reports/stats).
// The grid: when every seed logged the curve at the same x (evaluation points, GRPO
// iterations) those x; otherwise the cell's evaluation grid (x of eval_return in its first
// finished trial), each seed's value at grid point g_k being the mean of its points with
// g_{k-1} < x <= g_k (training episodes end at arbitrary steps); with no evaluation grid,
// 50 equal bins over [0, max x]. A grid point where no seed has a value is left out.
// With by_index (a plot's `x: episodes`), x is each point's 1-based index instead (the episode
// of a per-episode curve) and the grid 200 equal bins over [0, the longest run's n].
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "core/results.hpp"
#include "reports/metrics.hpp"

namespace erts::reports {

struct Band {
  std::string label;  // the cell
  std::vector<double> x, mean, lo, hi;
  std::vector<int> seeds;  // how many seeds contributed at each x
};

// Bands for `curve`, one per cell with at least one finished trial that logged it, in the
// order of `trials` (design order).
std::vector<Band> curve_bands(const std::vector<const TrialResult*>& trials, const std::string& curve,
                              bool by_index = false);

struct SweepPoint {
  double x;                // the parameter level
  int n = 0, reached = 0;  // defined values, finite values
  double mean, lo, hi;     // NaN unless every seed reached
  double median;
};

// One point per numeric level of `param` (a factor name or config path), sorted by level.
// Levels that are not numbers are an error (std::invalid_argument naming the level).
std::vector<SweepPoint> sweep_points(const std::vector<const TrialResult*>& trials, const Metric& m,
                                     const std::string& param);

}  // namespace erts::reports
