#include "reports/stats.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace erts::reports {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(Stats, SplitMix64ReferenceVector) {
  SplitMix64 g(0);
  EXPECT_EQ(g.next(), 0xe220a8397b1dcdafULL);  // Vigna's splitmix64.c, seed 0
  SplitMix64 h(42);
  for (int i = 0; i < 1000; ++i) EXPECT_LT(h.below(7), 7u);
}

TEST(Stats, MeanMedianPercentile) {
  EXPECT_DOUBLE_EQ(mean({1, 2, 3, 4}), 2.5);
  EXPECT_DOUBLE_EQ(median({1, 2, 3, 4}), 2.5);
  EXPECT_DOUBLE_EQ(median({3, 1, 2}), 2);
  EXPECT_DOUBLE_EQ(percentile({1, 2, 3, 4, 5}, 25), 2.0);   // numpy.percentile, linear
  EXPECT_DOUBLE_EQ(percentile({1, 2, 3, 4, 5}, 10), 1.4);
  EXPECT_DOUBLE_EQ(percentile({5, 1, 4, 2, 3}, 100), 5);
}

TEST(Stats, InterquartileMeanAsScipyTrimMean) {
  // n = 10: drop 2 from each end, mean of 3..8
  EXPECT_DOUBLE_EQ(iqm({1, 2, 3, 4, 5, 6, 7, 8, 9, 10}), 5.5);
  EXPECT_DOUBLE_EQ(iqm({100, 2, 3, 4, 5, 6, 7, 8, 9, 1}), 5.5);  // outlier trimmed
  EXPECT_DOUBLE_EQ(iqm({1, 2, 3, 10}), 2.5);                      // n = 4: drop 1 each end
  EXPECT_DOUBLE_EQ(iqm({1, 2, 9}), 4);                            // n = 3: drop none
  EXPECT_DOUBLE_EQ(iqm({1000, kInf, 2000, 3000, 4000}), 3000);    // +inf trimmed away
}

TEST(Stats, BootstrapIsReproducibleAndSensible) {
  const std::vector<double> v = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9};
  const Interval a = bootstrap_ci(v), b = bootstrap_ci(v);
  EXPECT_EQ(a.lo, b.lo);
  EXPECT_EQ(a.hi, b.hi);
  // mean 4.5, standard error sqrt(8.25 / 10) = 0.908: a 95% CI of about 4.5 -+ 1.78
  EXPECT_GT(a.lo, 2.5);
  EXPECT_LT(a.lo, 3.0);
  EXPECT_GT(a.hi, 6.0);
  EXPECT_LT(a.hi, 6.5);
  const Interval c = bootstrap_ci({7, 7, 7});
  EXPECT_EQ(c.lo, 7);
  EXPECT_EQ(c.hi, 7);
  const Interval one = bootstrap_ci({3.5});
  EXPECT_EQ(one.lo, 3.5);
  EXPECT_EQ(one.hi, 3.5);
  // a different seed gives a (slightly) different interval: the seed is really used
  // (integer data would give means on a 0.1 grid that two seeds can share).
  const std::vector<double> w = {0.13, 1.71, 2.9, 3.05, 4.4, 5.62, 6.01, 7.3, 8.8, 9.27};
  const Interval d0 = bootstrap_ci(w), d1 = bootstrap_ci(w, 0.95, kBootstrapResamples, 1);
  EXPECT_TRUE(d0.lo != d1.lo || d0.hi != d1.hi);
}

TEST(Stats, NeverReachedIsNotAveragedAway) {
  const Summary s = summarize({1000, 2000, kInf});
  EXPECT_EQ(s.n, 3);
  EXPECT_EQ(s.reached, 2);
  EXPECT_FALSE(s.all_reached());
  EXPECT_TRUE(std::isnan(s.mean));
  EXPECT_TRUE(std::isnan(s.ci_lo));
  EXPECT_DOUBLE_EQ(s.median, 2000);
  const Summary t = summarize({kInf, kInf, 1000});
  EXPECT_TRUE(std::isinf(t.median));
  EXPECT_EQ(t.reached, 1);
  const Summary u = summarize({kInf, 1000, 2000, kInf});
  EXPECT_TRUE(std::isinf(u.median));  // (2000 + inf) / 2
}

TEST(Stats, UndefinedValuesAreDropped) {
  const Summary s = summarize({2, kNaN, 4});
  EXPECT_EQ(s.n, 2);
  EXPECT_DOUBLE_EQ(s.mean, 3);
  EXPECT_DOUBLE_EQ(s.median, 3);
  const Summary e = summarize({kNaN});
  EXPECT_EQ(e.n, 0);
  EXPECT_TRUE(std::isnan(e.mean) && std::isnan(e.median) && std::isnan(e.iqm));
}

TEST(Stats, ProbabilityOfImprovement) {
  // pairs (3,1)=1 (3,3)=0.5 (4,1)=1 (4,3)=1: 3.5 / 4
  EXPECT_DOUBLE_EQ(probability_of_improvement({3, 4}, {1, 3}, Better::higher), 0.875);
  EXPECT_DOUBLE_EQ(probability_of_improvement({3, 4}, {1, 3}, Better::lower), 0.125);
  EXPECT_DOUBLE_EQ(probability_of_improvement({5, 5}, {5}, Better::higher), 0.5);
  // steps_to: reaching at all beats never, never ties never
  EXPECT_DOUBLE_EQ(probability_of_improvement({1000}, {kInf}, Better::lower), 1.0);
  EXPECT_DOUBLE_EQ(probability_of_improvement({kInf}, {kInf}, Better::lower), 0.5);
  // (inf,1000)=0 (inf,inf)=0.5 (500,1000)=1 (500,inf)=1: 2.5 / 4
  EXPECT_DOUBLE_EQ(probability_of_improvement({kInf, 500}, {1000, kInf}, Better::lower), 0.625);
  EXPECT_TRUE(std::isnan(probability_of_improvement({1}, {}, Better::higher)));
  EXPECT_TRUE(std::isnan(probability_of_improvement({1}, {2}, Better::none)));
}

}  // namespace
}  // namespace erts::reports
