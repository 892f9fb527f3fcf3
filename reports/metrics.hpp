// Per-trial metrics: one number from one trial's logged curves, named by an expression string
// that a manifest's `metrics:` list and a table's `columns:` use verbatim.
//
// Definitions (docs/manifests.md quotes this block). C is a curve name from core/trial_log.hpp
// (eval_return, return, length, tau, signal, ...); its points (x_i, y_i), i = 1..n, are taken
// in logged order. X is a number (e.g. 200, -100, 0.5, 2e3); N a positive integer; `op` one of
// >  >=  <  <=  and "y op X" is the comparison of a point's y with X.
//
//   peak(C)                  max_i y_i                       (the paper's "Peak reward")
//   final(C)                 y_n, the last logged value      ("Final tau")
//   mean(C)                  (1/n) sum_i y_i                 (Table 4's "Mean length (all)")
//   steps_to(C op X)         x_i of the first point with y_i op X; +inf when no point does
//                            ("Steps to > 200"; +inf is "never", see reports/stats.hpp)
//   count(C op X)            number of points with y_i op X  ("500.0 (3 times)" is
//                            count(eval_return >= 500))
//   best_rolling_mean(N, C)  max over the windows of m = min(N, n) consecutive points of their
//                            mean (Section 6's "best 50-episode rolling average")
//   steps_to_best_rolling_mean(N, C)
//                            x of the last point of the first window where best_rolling_mean(N,
//                            C) is reached ("when was the best rolling-50 reached", in env steps
//                            for a curve logged against env steps)
//   episodes_to_best_rolling_mean(N, C)
//                            i of that same last point: for a per-episode curve (return,
//                            length), the episode at which the best rolling mean was first
//                            reached (Section 6's "first reached at episode 12,300")
//   count_rolling_mean(N, C op X)
//                            number of windows of m consecutive points whose mean satisfies
//                            op X: for a per-episode curve, the episodes at which the
//                            rolling-N mean stood there ("how long it stayed near its best")
//   mean_last(N, C)          mean of the last m = min(N, n) points ("Mean length (last 100)")
//   frac_last(N, C op X)     fraction of the last m = min(N, n) points with y_i op X
//                            ("Fraction at cap (last 100)" is frac_last(100, length >= 2000))
//
// A metric is undefined (NaN) for a trial whose log lacks curve C or where C is empty; the
// statistics drop undefined values and say how many remain. steps_to is the only metric that
// can be +inf. Thresholds are numbers only (write the cap out: `length >= 2000`).
//
// Direction, for "best in bold" and the probability of improvement: steps_to is lower-better;
// peak, mean, count, best_rolling_mean, count_rolling_mean, mean_last and frac_last are
// higher-better; final has no default (a final tau is neither good nor bad), nor have
// steps_to_best_rolling_mean and episodes_to_best_rolling_mean (earlier is not better when the
// best is lower); a table column may declare one.
#pragma once
#include <optional>
#include <string>

#include "core/trial_log.hpp"

namespace erts::reports {

enum class Better { higher, lower, none };

struct Metric {
  enum class Kind {
    peak, final, mean, steps_to, count, best_rolling_mean, steps_to_best_rolling_mean, mean_last,
    frac_last, episodes_to_best_rolling_mean, count_rolling_mean
  };
  enum class Op { gt, ge, lt, le };
  Kind kind = Kind::peak;
  std::string curve;
  Op op = Op::gt;        // steps_to, count, frac_last
  double threshold = 0;  // steps_to, count, frac_last, count_rolling_mean
  int n = 0;             // the window of the rolling means, mean_last, frac_last

  // Canonical text: single spaces, shortest round-trip numbers ("steps_to(eval_return > 200)").
  // Two spellings of one metric have the same canonical text; tables and CSV use it as the key.
  std::string text() const;
  Better default_better() const;
  bool holds(double y) const;  // y op threshold
};

// Parses an expression; throws std::invalid_argument whose message names the expression and
// the character where it goes wrong ("metric 'peek(eval_return)': unknown function 'peek' ...").
Metric parse_metric(const std::string& expr);

// nullopt when `expr` parses, else parse_metric's message.
std::optional<std::string> validate_metric(const std::string& expr);

// The metric's value on one trial's log (NaN: undefined, +inf: steps_to never reached).
double evaluate(const Metric& m, const TrialLog& log);
double evaluate(const std::string& expr, const TrialLog& log);

}  // namespace erts::reports
