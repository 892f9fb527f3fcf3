#include "reports/spec.hpp"

#include <gtest/gtest.h>

namespace erts::reports {
namespace {

using nlohmann::json;

void expect_error(const json& metrics, const json& report, const std::string& fragment) {
  const auto e = validate_report_spec(metrics, report);
  ASSERT_TRUE(e.has_value()) << report.dump();
  EXPECT_NE(e->find(fragment), std::string::npos) << *e;
}

TEST(Spec, DefaultsWithoutAReportSection) {
  const ReportSpec s = parse_report_spec(json{"peak(eval_return)", "steps_to(eval_return>200)"}, json());
  ASSERT_EQ(s.tables.size(), 1u);
  EXPECT_EQ(s.tables[0].name, "results");
  ASSERT_EQ(s.tables[0].columns.size(), 2u);
  EXPECT_EQ(s.tables[0].columns[1].key, "steps_to(eval_return > 200)");
  EXPECT_EQ(s.tables[0].columns[1].better, Better::lower);
  EXPECT_EQ(s.tables[0].columns[1].digits, 0);
  ASSERT_EQ(s.plots.size(), 2u);
  EXPECT_EQ(s.plots[0].name, "learning_curve_eval_return");
  EXPECT_EQ(s.plots[1].beside, "signal");
}

TEST(Spec, FullSpecParses) {
  const json report = json::parse(R"json({
    "baseline": "VDBE-Softmax",
    "tables": [{"name": "table1", "title": "T", "rows": "cell", "row_header": "Strategy",
                "columns": ["peak(eval_return)", {"metric": "final(tau)", "label": "Final tau",
                            "better": "lower", "digits": 2}],
                "paper": {"Fixed": {"peak(eval_return)": 289.2, "final( tau )": null}}}],
    "plots": ["learning_curve(return)", "sweep(peak(eval_return), kappa)",
              {"type": "trace", "curve": "tau", "beside": "", "split": "env.id"}]
  })json");
  const ReportSpec s = parse_report_spec(json{"peak(eval_return)"}, report);
  EXPECT_EQ(s.tables[0].baseline, "VDBE-Softmax");
  EXPECT_EQ(s.tables[0].columns[1].better, Better::lower);
  EXPECT_EQ(s.tables[0].columns[1].digits, 2);
  EXPECT_TRUE(s.tables[0].paper["Fixed"].contains("final(tau)"));  // canonical key
  EXPECT_EQ(s.plots[1].kind, PlotSpec::Kind::sweep);
  EXPECT_EQ(s.plots[1].param, "kappa");
  EXPECT_EQ(s.plots[1].metric->text(), "peak(eval_return)");
  EXPECT_EQ(s.plots[2].beside, "");
  EXPECT_EQ(s.plots[2].split, "env.id");
}

TEST(Spec, ErrorsNameTheJsonPath) {
  expect_error(json{"peak(eval_return)", "peek(tau)"}, json(), "metrics[1]: metric 'peek(tau)'");
  expect_error(json{"final(tau)", "final( tau )"}, json(), "metrics[1]: duplicate metric final(tau)");
  expect_error(json(), json{{"tables", json::array({json{{"columns", json{"peak(x)", "mean_last(0, x)"}}}})}},
               "report.tables[0].columns[1]: metric 'mean_last(0, x)'");
  expect_error(json(), json{{"tables", json::array({json{{"colums", json{"peak(x)"}}}})}},
               "report.tables[0].colums: unknown key");
  expect_error(json(), json{{"tables", json::array({json{{"columns", json{json{{"metric", "peak(x)"}, {"better", "up"}}}}}})}},
               "report.tables[0].columns[0].better: expected higher, lower or none");
  expect_error(json(), json{{"tables", json::array({json{{"name", "a b"}, {"columns", json{"peak(x)"}}}})}},
               "report.tables[0].name");
  expect_error(json(), json{{"tables", json::array({json{{"columns", json{"peak(x)"}},
                                                          {"paper", json{{"A", json{{"final(x)", 1}}}}}}})}},
               "report.tables[0].paper.\"A\".\"final(x)\": not a column of this table");
  expect_error(json(), json{{"tables", json::array({json{{"columns", json{"peak(x)"}},
                                                          {"paper", json{{"A", json{{"peak(x)", "big"}}}}}}})}},
               "expected a number, \"never\" or null");
  expect_error(json(), json{{"plots", json{"histogram(x)"}}}, "report.plots[0]: unknown plot type 'histogram'");
  expect_error(json(), json{{"plots", json{"sweep(peak(x))"}}}, "report.plots[0]: sweep needs (METRIC, PARAM)");
  expect_error(json(), json{{"plots", json{json{{"type", "sweep"}, {"metric", "peak(x)"}, {"param", "k"}, {"marker", "bad("}}}}},
               "report.plots[0].marker: metric 'bad('");
  expect_error(json(), json{{"plots", json{"trace(tau)", "trace(tau)"}}}, "report.plots[1]: duplicate plot name");
  expect_error(json(), json{{"plots", json{json{{"type", "learning_curve"}, {"curve", "return"}, {"x", "epsiodes"}}}}},
               "report.plots[0].x: expected episodes or logged");
  {
    const ReportSpec s = parse_report_spec(
        json(), json{{"plots", json{json{{"type", "learning_curve"}, {"curve", "return"}, {"x", "episodes"}}}}});
    ASSERT_EQ(s.plots.size(), 1u);
    EXPECT_TRUE(s.plots[0].x_episodes);
  }
  expect_error(json(), json{{"bseline", "x"}}, "report.bseline: unknown key");
  expect_error(json(), json{{"tables", json::array({json::object()})}}, "report.tables[0]: no `columns`");
  EXPECT_FALSE(validate_report_spec(json{"peak(x)"}, json{{"baseline", "A"}}).has_value());
}

TEST(Spec, PlotsDefaultOnlyWhenTheKeyIsAbsent) {
  EXPECT_EQ(parse_report_spec(json{"peak(x)"}, json{{"baseline", "A"}}).plots.size(), 2u);
  EXPECT_EQ(parse_report_spec(json{"peak(x)"}, json{{"plots", json::array()}}).plots.size(), 0u);
}

}  // namespace
}  // namespace erts::reports
