#include "reports/csv.hpp"

#include <gtest/gtest.h>

#include <sstream>

#include "fixture.hpp"
#include "reports/spec.hpp"

namespace erts::reports {
namespace {

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string l; std::getline(ss, l);) out.push_back(l);
  return out;
}

TEST(Csv, FieldsAreQuotedOnlyWhenNeeded) {
  EXPECT_EQ(csv_field("plain"), "plain");
  EXPECT_EQ(csv_field("a,b"), "\"a,b\"");
  EXPECT_EQ(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
}

TEST(Csv, OneRowPerTrialAndMetric) {
  const StudyResults r = testing::small_study();
  const auto spec = parse_report_spec(r.metrics, r.report);
  const auto rows = lines(trials_csv(r.study, trial_metrics(r, spec.metrics)));
  ASSERT_EQ(rows.size(), 1u + 9 * 3);
  EXPECT_EQ(rows[0], "study,trial_id,cell_id,cell,seed,status,metric,value,wall_s,env_steps,error");
  const TrialResult& t0 = r.trials[0];
  EXPECT_EQ(rows[1], "golden," + t0.trial_id + "," + t0.cell_id + ",Fixed tau=0.1,0,done,peak(eval_return),260,2,2000,");
  EXPECT_EQ(rows[2], "golden," + t0.trial_id + "," + t0.cell_id + ",Fixed tau=0.1,0,done,steps_to(eval_return > 200),1500,2,2000,");
  EXPECT_EQ(rows[3], "golden," + t0.trial_id + "," + t0.cell_id + ",Fixed tau=0.1,0,done,final(tau),0.10000000000000001,2,2000,");
  // Anneal seed 0 never exceeds 200: inf; seed 2 failed: empty value and its reason
  EXPECT_NE(rows[20].find(",Anneal 3.0 -> 0.2,0,done,steps_to(eval_return > 200),inf,"), std::string::npos) << rows[20];
  EXPECT_NE(rows[25].find(",Anneal 3.0 -> 0.2,2,failed,peak(eval_return),,0.5,812,tau is NaN at update 812"),
            std::string::npos) << rows[25];
}

TEST(Csv, SummaryHasOneRowPerEntryWithExactNumbers) {
  const StudyResults r = testing::small_study();
  const Table t = build_table(r, parse_report_spec(r.metrics, r.report).tables.at(0));
  const auto rows = lines(summary_csv(t));
  ASSERT_EQ(rows.size(), 1u + 3 * 3);
  EXPECT_EQ(rows[0],
            "table,group,row,metric,better,n,reached,mean,ci_lo,ci_hi,median,iqm,paper,paper_fit,best,"
            "baseline,p_improvement,trials,failed");
  EXPECT_EQ(rows[1], "table1,,Fixed tau=0.1,peak(eval_return),higher,3,3,260,230,290,260,260,289.19999999999999,inside,0,Fixed tau=0.1,,3,0");
  EXPECT_EQ(rows[4], "table1,,ERTS (kappa=2.0),peak(eval_return),higher,3,3,490,470,500,500,490,500,inside,1,Fixed tau=0.1,1,3,0");
  // Anneal steps_to: 1 of 2 reached: no mean, median +inf, paper never, fit unknown
  EXPECT_EQ(rows[8], "table1,,Anneal 3.0 -> 0.2,steps_to(eval_return > 200),lower,2,1,,,,inf,inf,inf,unknown,0,Fixed tau=0.1,0.083333333333333329,3,1");
}

}  // namespace
}  // namespace erts::reports
