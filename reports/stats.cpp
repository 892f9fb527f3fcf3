#include "reports/stats.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace erts::reports {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<double> defined(const std::vector<double>& v) {
  std::vector<double> out;
  for (double x : v)
    if (!std::isnan(x)) out.push_back(x);
  return out;
}
}  // namespace

std::uint64_t SplitMix64::next() {
  std::uint64_t z = (s_ += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::uint64_t SplitMix64::below(std::uint64_t bound) {
  if (bound == 0) throw std::invalid_argument("SplitMix64::below(0)");
  // Reject the top partial block so every residue is equally likely.
  const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() -
                              std::numeric_limits<std::uint64_t>::max() % bound;
  std::uint64_t r;
  do r = next();
  while (r >= limit);
  return r % bound;
}

double mean(const std::vector<double>& v) {
  if (v.empty()) return kNaN;
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

namespace {
// percentile() of an already sorted, non-empty v.
double percentile_of_sorted(const std::vector<double>& v, double q) {
  const double pos = q / 100.0 * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  const double frac = pos - static_cast<double>(lo);
  if (frac == 0 || v[lo] == v[hi]) return v[lo];  // also keeps +inf out of inf - inf
  return v[lo] + (v[hi] - v[lo]) * frac;
}
}  // namespace

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  return percentile_of_sorted(v, q);
}

double median(std::vector<double> v) { return percentile(std::move(v), 50); }

double iqm(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const std::size_t cut = v.size() / 4;  // floor(0.25 n), as scipy's trim_mean
  std::vector<double> mid(v.begin() + static_cast<std::ptrdiff_t>(cut),
                          v.end() - static_cast<std::ptrdiff_t>(cut));
  return mean(mid);
}

Interval bootstrap_ci(const std::vector<double>& v, double level, int resamples,
                      std::uint64_t seed) {
  if (v.empty()) return {kNaN, kNaN};
  SplitMix64 rng(seed);
  std::vector<double> means(static_cast<std::size_t>(resamples));
  const std::uint64_t n = v.size();
  for (auto& m : means) {
    double s = 0;
    for (std::uint64_t i = 0; i < n; ++i) s += v[rng.below(n)];
    m = s / static_cast<double>(n);
  }
  const double tail = (1 - level) / 2 * 100;
  std::sort(means.begin(), means.end());  // once for both ends
  return {percentile_of_sorted(means, tail), percentile_of_sorted(means, 100 - tail)};
}

Summary summarize(const std::vector<double>& values) {
  Summary s;
  std::vector<double> v = defined(values);
  s.n = static_cast<int>(v.size());
  s.reached = static_cast<int>(std::count_if(v.begin(), v.end(), [](double x) { return std::isfinite(x); }));
  if (v.empty()) {
    s.mean = s.ci_lo = s.ci_hi = s.median = s.iqm = kNaN;
    return s;
  }
  s.median = median(v);
  s.iqm = iqm(v);
  if (s.all_reached()) {
    s.mean = mean(v);
    Interval ci = bootstrap_ci(v);
    s.ci_lo = ci.lo;
    s.ci_hi = ci.hi;
  } else {
    s.mean = s.ci_lo = s.ci_hi = kNaN;
  }
  return s;
}

double probability_of_improvement(const std::vector<double>& x_all, const std::vector<double>& y_all,
                                  Better better) {
  std::vector<double> x = defined(x_all), y = defined(y_all);
  if (x.empty() || y.empty() || better == Better::none) return kNaN;
  double score = 0;
  for (double a : x)
    for (double b : y) {
      if (a == b) score += 0.5;
      else if (better == Better::higher ? a > b : a < b) score += 1;
    }
  return score / (static_cast<double>(x.size()) * static_cast<double>(y.size()));
}

}  // namespace erts::reports
