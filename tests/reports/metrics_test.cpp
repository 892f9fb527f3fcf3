#include "reports/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace erts::reports {
namespace {

TrialLog hand_log() {
  TrialLog log;
  // eval points 500..2000: 100, 250, 180, 500
  const double y[] = {100, 250, 180, 500};
  for (int i = 0; i < 4; ++i) log.series("eval_return").add(500.0 * (i + 1), y[i]);
  // training episode lengths
  const double len[] = {20, 2000, 1500, 2000, 2000};
  for (int i = 0; i < 5; ++i) log.series("length").add(100.0 * (i + 1), len[i]);
  log.series("empty");
  return log;
}

TEST(Metrics, EveryKindOnAHandMadeCurve) {
  const TrialLog log = hand_log();
  EXPECT_EQ(evaluate("peak(eval_return)", log), 500);
  EXPECT_EQ(evaluate("final(eval_return)", log), 500);
  EXPECT_DOUBLE_EQ(evaluate("mean(eval_return)", log), 257.5);
  EXPECT_EQ(evaluate("steps_to(eval_return > 200)", log), 1000);
  EXPECT_EQ(evaluate("steps_to(eval_return > 250)", log), 2000);   // strict: 250 is not > 250
  EXPECT_EQ(evaluate("steps_to(eval_return >= 250)", log), 1000);
  EXPECT_EQ(evaluate("steps_to(eval_return < 150)", log), 500);
  EXPECT_EQ(evaluate("count(eval_return >= 180)", log), 3);
  EXPECT_EQ(evaluate("count(eval_return > 500)", log), 0);
  EXPECT_EQ(evaluate("count(eval_return <= 180)", log), 2);
  // windows of 2: (100+250)/2=175, (250+180)/2=215, (180+500)/2=340
  EXPECT_DOUBLE_EQ(evaluate("best_rolling_mean(2, eval_return)", log), 340);
  EXPECT_DOUBLE_EQ(evaluate("best_rolling_mean(3, eval_return)", log), (250 + 180 + 500) / 3.0);
  EXPECT_DOUBLE_EQ(evaluate("best_rolling_mean(50, eval_return)", log), 257.5);  // window = whole curve
  // where the best window ends: (180+500)/2 ends at x = 2000; of 3, (250+180+500) at 2000 too
  EXPECT_EQ(evaluate("steps_to_best_rolling_mean(2, eval_return)", log), 2000);
  EXPECT_EQ(evaluate("steps_to_best_rolling_mean(1, eval_return)", log), 2000);
  EXPECT_EQ(evaluate("steps_to_best_rolling_mean(50, eval_return)", log), 2000);  // whole curve
  EXPECT_EQ(evaluate("steps_to_best_rolling_mean(1, length)", log), 200);  // first of the 2000s
  EXPECT_EQ(evaluate("steps_to_best_rolling_mean(2, length)", log), 500);  // (2000+2000)/2, last
  // the same windows counted from the curve's start: the first best window of 2 ends at point 4
  EXPECT_EQ(evaluate("episodes_to_best_rolling_mean(2, eval_return)", log), 4);
  EXPECT_EQ(evaluate("episodes_to_best_rolling_mean(50, eval_return)", log), 4);  // whole curve
  EXPECT_EQ(evaluate("episodes_to_best_rolling_mean(1, length)", log), 2);  // the first 2000
  // windows of 2 with a mean >= 215: 215 and 340; > 215: 340 only
  EXPECT_EQ(evaluate("count_rolling_mean(2, eval_return >= 215)", log), 2);
  EXPECT_EQ(evaluate("count_rolling_mean(2, eval_return > 215)", log), 1);
  EXPECT_EQ(evaluate("count_rolling_mean(50, eval_return > 257)", log), 1);  // whole curve: 257.5
  EXPECT_DOUBLE_EQ(evaluate("mean_last(2, eval_return)", log), 340);
  EXPECT_DOUBLE_EQ(evaluate("mean_last(10, eval_return)", log), 257.5);
  // last 3 lengths 1500, 2000, 2000: two at the cap
  EXPECT_DOUBLE_EQ(evaluate("frac_last(3, length >= 2000)", log), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(evaluate("frac_last(100, length >= 2000)", log), 3.0 / 5.0);
  EXPECT_DOUBLE_EQ(evaluate("mean_last(2, length)", log), 2000);
}

TEST(Metrics, NeverReachedIsInfinityAndMissingCurvesAreUndefined) {
  const TrialLog log = hand_log();
  const double never = evaluate("steps_to(eval_return > 500)", log);
  EXPECT_TRUE(std::isinf(never) && never > 0);
  EXPECT_TRUE(std::isnan(evaluate("peak(tau)", log)));
  EXPECT_TRUE(std::isnan(evaluate("steps_to(empty > 0)", log)));
  EXPECT_TRUE(std::isnan(evaluate("frac_last(5, empty >= 1)", log)));
}

TEST(Metrics, CanonicalTextIgnoresSpacingAndNumberSpelling) {
  EXPECT_EQ(parse_metric("steps_to( eval_return>2e2 )").text(), "steps_to(eval_return > 200)");
  EXPECT_EQ(parse_metric("steps_to(eval_return > -100.0)").text(), "steps_to(eval_return > -100)");
  EXPECT_EQ(parse_metric("frac_last(100,length>=2000)").text(), "frac_last(100, length >= 2000)");
  EXPECT_EQ(parse_metric("best_rolling_mean(50 , return)").text(), "best_rolling_mean(50, return)");
  EXPECT_EQ(parse_metric("count(eval_return <= 0.5)").text(), "count(eval_return <= 0.5)");
}

TEST(Metrics, Directions) {
  EXPECT_EQ(parse_metric("steps_to(eval_return > 1)").default_better(), Better::lower);
  EXPECT_EQ(parse_metric("peak(eval_return)").default_better(), Better::higher);
  EXPECT_EQ(parse_metric("frac_last(10, length >= 1)").default_better(), Better::higher);
  EXPECT_EQ(parse_metric("final(tau)").default_better(), Better::none);
}

void expect_error(const std::string& expr, const std::string& fragment) {
  const auto e = validate_metric(expr);
  ASSERT_TRUE(e.has_value()) << expr;
  EXPECT_NE(e->find("'" + expr + "'"), std::string::npos) << *e;
  EXPECT_NE(e->find(fragment), std::string::npos) << *e;
}

TEST(Metrics, ParseErrorsNameTheExpressionAndWhere) {
  EXPECT_FALSE(validate_metric("peak(eval_return)").has_value());
  expect_error("peek(eval_return)", "unknown function 'peek'");
  expect_error("steps_to(eval_return 200)", "expected a comparison");
  expect_error("steps_to(eval_return > abc)", "expected a finite number");
  expect_error("steps_to(eval_return > inf)", "expected a finite number");
  expect_error("mean_last(0, length)", "positive integer");
  expect_error("mean_last(length)", "positive integer");
  expect_error("peak(eval_return", "expected ')'");
  expect_error("peak(eval_return) x", "unexpected text");
  expect_error("peak()", "expected a curve name");
  expect_error("", "expected a metric function");
  expect_error("final(tau > 1)", "expected ')'");
  EXPECT_NE(validate_metric("steps_to(eval_return 200)")->find("character 22"), std::string::npos);
}

}  // namespace
}  // namespace erts::reports
