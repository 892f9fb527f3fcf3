#include "reports/report.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "core/error.hpp"
#include "fixture.hpp"
#include "reports/plots.hpp"

namespace erts::reports {
namespace {
namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

TEST(Report, WritesMarkdownTablesCsvAndPlots) {
  const fs::path d = fs::temp_directory_path() / ("erts_report_" + std::to_string(::getpid()));
  fs::remove_all(d);
  write_report(testing::small_study(), d.string());
  const std::string md = slurp(d / "report.md");
  EXPECT_NE(md.find("# Golden study (2,000 steps)"), std::string::npos);
  EXPECT_NE(md.find("9 trials, 8 finished, 1 failed"), std::string::npos);
  EXPECT_NE(md.find("| git_commit | 0123abc |"), std::string::npos);
  EXPECT_NE(md.find("**490.0 [470.0, 500.0]**"), std::string::npos);
  EXPECT_NE(md.find("[tables/table1.tex](tables/table1.tex)"), std::string::npos);
  EXPECT_NE(md.find("| Anneal 3.0 -> 0.2 | 2 | `"), std::string::npos);  // failures table
  EXPECT_NE(md.find("tau is NaN at update 812"), std::string::npos);
  EXPECT_NE(md.find("| Fixed tau=0.1 | 1 | done | 3.00 | 2000 | 667 |"), std::string::npos);  // steps/s
  EXPECT_TRUE(fs::exists(d / "tables/table1.tex"));
  EXPECT_TRUE(fs::exists(d / "tables/table1.csv"));
  EXPECT_TRUE(fs::exists(d / "tables/trials.csv"));
  if (gnuplot_available()) {
    EXPECT_NE(md.find("](plots/learning_curve_eval_return.png)"), std::string::npos);
    EXPECT_GT(fs::file_size(d / "plots/learning_curve_eval_return.png"), 1000u);
    EXPECT_GT(fs::file_size(d / "plots/trace_tau.png"), 1000u);
  }
  // Regenerating gives the same text (fixed bootstrap seed).
  write_report(testing::small_study(), d.string());
  EXPECT_EQ(md, slurp(d / "report.md"));
  fs::remove_all(d);
}

// "{seeds}" in a title becomes the number of seeds the run used, not what a manifest once said.
TEST(Report, TitlesSayHowManySeedsTheRunUsed) {
  StudyResults r = testing::small_study();
  r.title = "Golden study, {seeds} seeds";
  r.report["tables"][0]["title"] = "Table over {seeds} seeds";
  const std::size_t n = seeds_of(r);
  ASSERT_GT(n, 0u);
  const fs::path d = fs::temp_directory_path() / ("erts_report_seeds_" + std::to_string(::getpid()));
  fs::remove_all(d);
  write_report(r, d.string());
  const std::string md = slurp(d / "report.md");
  EXPECT_NE(md.find("# Golden study, " + std::to_string(n) + " seeds"), std::string::npos) << md;
  EXPECT_NE(md.find("Table over " + std::to_string(n) + " seeds"), std::string::npos) << md;
  EXPECT_EQ(md.find("{seeds}"), std::string::npos) << md;
  fs::remove_all(d);
}

TEST(Report, BadSpecIsBadInputAndWritesNothing) {
  StudyResults r = testing::small_study();
  r.report["tables"][0]["columns"][0] = "peek(eval_return)";
  const fs::path d = fs::temp_directory_path() / ("erts_report_bad_" + std::to_string(::getpid()));
  fs::remove_all(d);
  try {
    write_report(r, d.string());
    FAIL() << "expected BadInput";
  } catch (const BadInput& e) {
    EXPECT_NE(std::string(e.what()).find("manifests/golden.yaml: report.tables[0].columns[0]"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(d));
}

}  // namespace
}  // namespace erts::reports
