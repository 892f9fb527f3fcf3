// Statistics across seeds, computed once per (cell, metric) and handed to emitters that only
// format them (docs/architecture.md, data flow: data -> statistics -> emitter).
//
// Conventions:
// - Undefined values (NaN: the trial failed or never logged the curve) are dropped; n counts
//   what remains.
// - "Never reached" (+inf, from steps_to) is never averaged away: `reached` counts the finite
//   values and, when reached < n, mean and CI are undefined (NaN) and the emitters print
//   "k/n reached, median X". The median and IQM are order statistics and keep +inf as the
//   largest value, so they are +inf ("never") only when the middle of the sample never reached.
// - 95% CI: percentile bootstrap of the mean, 10,000 resamples drawn with a fixed seed, so a
//   report is bit-reproducible. Percentiles interpolate linearly (numpy's default).
// - IQM: the interquartile mean as rliable computes it, scipy.stats.trim_mean(x, 0.25): drop
//   floor(0.25 n) values from each end of the sorted sample, average the rest.
// - Probability of improvement (rliable, Agarwal et al. 2021): P(X > Y) =
//   (1 / (n m)) sum_i sum_j S(x_i, y_j), S = 1 if x_i is better than y_j, 1/2 if equal, 0 if
//   worse; "better" is larger for higher-better metrics and smaller for lower-better ones
//   (steps_to: +inf ties +inf and loses to any finite value).
#pragma once
#include <cstdint>
#include <vector>

#include "reports/metrics.hpp"

namespace erts::reports {

inline constexpr int kBootstrapResamples = 10000;
inline constexpr std::uint64_t kBootstrapSeed = 0x65727473'43490001ULL;  // "ertsCI" + 1

struct Summary {
  int n = 0;        // defined values
  int reached = 0;  // finite values (== n unless steps_to never reached)
  double mean = 0, ci_lo = 0, ci_hi = 0;  // NaN when n == 0 or reached < n
  double median = 0, iqm = 0;             // NaN when n == 0; may be +inf
  bool all_reached() const { return n > 0 && reached == n; }
};

// SplitMix64 (Steele, Lea, Flood 2014): the bootstrap's own tiny generator, so reports do not
// depend on the training RNG library.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next();
  std::uint64_t below(std::uint64_t bound);  // uniform in [0, bound), rejection-sampled
 private:
  std::uint64_t s_;
};

double mean(const std::vector<double>& v);
double median(std::vector<double> v);
double iqm(std::vector<double> v);
double percentile(std::vector<double> v, double q);  // q in [0, 100], linear interpolation

struct Interval {
  double lo, hi;
};
// Percentile bootstrap CI of the mean (finite values only).
Interval bootstrap_ci(const std::vector<double>& v, double level = 0.95,
                      int resamples = kBootstrapResamples, std::uint64_t seed = kBootstrapSeed);

Summary summarize(const std::vector<double>& values);

// P(X better than Y) as above; NaN when either sample is empty or `better` is none.
double probability_of_improvement(const std::vector<double>& x, const std::vector<double>& y,
                                  Better better);

}  // namespace erts::reports
