// Golden outputs: the Markdown and LaTeX of small hand-built studies, compared as text
// (tests/reports/golden.hpp: ERTS_UPDATE_GOLDEN=1 rewrites them, to be reviewed as a diff).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "fixture.hpp"
#include "golden.hpp"
#include "reports/latex.hpp"
#include "reports/markdown.hpp"
#include "reports/spec.hpp"
#include "reports/table.hpp"

namespace erts::reports {
namespace {

namespace fs = std::filesystem;
using testing::check_golden;
using testing::kGolden;

Table table_of(const StudyResults& r, std::size_t i = 0) {
  return build_table(r, parse_report_spec(r.metrics, r.report).tables.at(i));
}

TEST(Emitters, TableModelHoldsTheHandComputedNumbers) {
  const Table t = table_of(testing::small_study());
  ASSERT_EQ(t.rows.size(), 3u);
  ASSERT_EQ(t.columns.size(), 3u);
  EXPECT_EQ(t.rows[0].label, "Fixed tau=0.1");
  EXPECT_DOUBLE_EQ(t.entries[0][0].s.mean, 260);
  EXPECT_DOUBLE_EQ(t.entries[1][0].s.mean, 490);
  EXPECT_TRUE(t.entries[1][0].best);   // peak: higher is better
  EXPECT_FALSE(t.entries[0][0].best);
  EXPECT_DOUBLE_EQ(t.entries[1][1].s.mean, 1000);
  EXPECT_TRUE(t.entries[1][1].best);   // steps_to: lower is better
  EXPECT_FALSE(t.entries[0][2].best);  // final(tau): no direction
  // Anneal: seed 2 failed, seed 0 never exceeds 200
  EXPECT_EQ(t.rows[2].failed, 1);
  EXPECT_EQ(t.entries[2][1].s.n, 2);
  EXPECT_EQ(t.entries[2][1].s.reached, 1);
  EXPECT_EQ(t.entries[2][1].fit, PaperFit::unknown);
  // Three seeds: a resample of three copies of the minimum has probability 1/27 > 2.5%, so
  // the percentile CI is exactly [min, max] of the seeds' values.
  EXPECT_EQ(t.entries[0][0].s.ci_lo, 230);
  EXPECT_EQ(t.entries[0][0].s.ci_hi, 290);
  EXPECT_EQ(t.entries[1][0].s.ci_lo, 470);
  EXPECT_EQ(t.entries[1][0].s.ci_hi, 500);
  EXPECT_EQ(t.entries[0][0].fit, PaperFit::inside);   // paper 289.2 in [230, 290]
  EXPECT_EQ(t.entries[0][1].fit, PaperFit::outside);  // paper 7000 steps, ours <= 2000
  EXPECT_EQ(t.entries[0][2].fit, PaperFit::inside);   // 0.1 exactly
  // P(ERTS peak > Fixed peak): 500,500,470 against 260,230,290: always better
  EXPECT_DOUBLE_EQ(t.entries[1][0].p_improvement, 1.0);
  EXPECT_TRUE(std::isnan(t.entries[0][0].p_improvement));  // the baseline itself
  EXPECT_TRUE(t.notes.empty());
}

TEST(Emitters, GroupedTableHasOneColumnGroupPerEnv) {
  const Table t = table_of(testing::grouped_study());
  ASSERT_EQ(t.groups, (std::vector<std::string>{"CartPole-v1", "MountainCar-v0"}));
  ASSERT_EQ(t.rows.size(), 2u);
  ASSERT_EQ(t.columns.size(), 4u);
  EXPECT_EQ(t.columns[2].group, "MountainCar-v0");
  EXPECT_DOUBLE_EQ(t.entries[0][0].s.mean, 405);   // CartPole peaks 400, 410
  EXPECT_DOUBLE_EQ(t.entries[1][2].s.mean, -151);  // MountainCar -156 + {0, 10}
  EXPECT_TRUE(t.entries[0][2].has_paper);
  EXPECT_FALSE(t.entries[0][3].has_paper);
}

TEST(Emitters, MarkdownGolden) {
  check_golden("table1.md", markdown_table(table_of(testing::small_study())));
}
TEST(Emitters, LatexGolden) {
  check_golden("table1.tex", latex_table(table_of(testing::small_study())));
}
TEST(Emitters, GroupedMarkdownGolden) {
  check_golden("table3.md", markdown_table(table_of(testing::grouped_study())));
}
TEST(Emitters, GroupedLatexGolden) {
  check_golden("table3.tex", latex_table(table_of(testing::grouped_study())));
}

TEST(Emitters, LatexEscapesTextModeSpecials) {
  EXPECT_EQ(latex_escape("a_b & 50% #1 {x} ~^\\"),
            "a\\_b \\& 50\\% \\#1 \\{x\\} \\textasciitilde{}\\textasciicircum{}\\textbackslash{}");
  EXPECT_EQ(latex_escape("Steps to > -100"), "Steps to $>$ $-$100");
  EXPECT_EQ(latex_escape("Anneal 2.0 -> 0.1"), "Anneal 2.0 $\\rightarrow$ 0.1");
  EXPECT_EQ(latex_escape("\xcf\x84=0.5"), "$\\tau$=0.5");
  // Other non-ASCII text is transliterated for pdflatex.
  EXPECT_EQ(latex_escape("M\xc3\xbcller \xc3\xa9"), "M\\\"{u}ller \\'{e}");
  EXPECT_EQ(latex_escape("\xce\xb1\xe2\x80\x93\xce\xb2"), "$\\alpha$--$\\beta$");
  EXPECT_EQ(latex_escape("\xe6\x97\xa5"), "?");
}

// A column where every row ties (all zeros) has no best row: nothing bolded in it.
TEST(Emitters, AnAllZeroColumnIsNotBolded) {
  StudyResults z = testing::small_study();
  for (auto& t : z.trials)
    if (auto* s = const_cast<Series*>(t.log.find("eval_return")))
      for (double& y : s->y) y = 0;
  const Table t = table_of(z);
  ASSERT_EQ(t.columns[0].label, "Peak reward");
  for (const auto& row : t.entries) EXPECT_FALSE(row[0].best);
  EXPECT_EQ(markdown_table(t).find("**0.0"), std::string::npos);
  EXPECT_EQ(latex_table(t).find("\\textbf{0.0"), std::string::npos);
}

// Markdown: user text cannot start emphasis or HTML, or end a cell.
TEST(Emitters, MarkdownEscapesUserText) {
  StudyResults r = testing::small_study();
  const std::string odd = "a*b*|<i>";
  for (auto& t : r.trials)
    if (t.cell == r.cells[0]) t.cell = odd;
  r.cells[0] = odd;
  const std::string md = markdown_table(table_of(r));
  EXPECT_NE(md.find("| a\\*b\\*\\|&lt;i> |"), std::string::npos) << md;
}

// "Compiling in a minimal document": golden/minimal.tex \input's table1.tex and table3.tex.
TEST(Emitters, LatexCompilesInAMinimalDocument) {
  // scripts/install-deps (make deps, run by make test) installs pdflatex and booktabs.
  ASSERT_EQ(std::system("pdflatex --version >/dev/null 2>&1"), 0)
      << "pdflatex not installed: run scripts/install-deps (texlive-latex-base, "
         "texlive-latex-recommended)";
  const fs::path tmp = fs::temp_directory_path() / ("erts_latex_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  fs::copy_file(kGolden / "minimal.tex", tmp / "minimal.tex", fs::copy_options::overwrite_existing);
  // A Unicode variant name (accents, Greek, dashes, quotes, CJK) must compile too.
  StudyResults uni = testing::small_study();
  const std::string odd = "M\xc3\xbcller \xc3\xa9t\xc3\xa9 \xce\xb1\xe2\x80\x93\xce\xb2 \xe2\x80\x9cq\xe2\x80\x9d \xe6\x97\xa5";
  for (auto& t : uni.trials)
    if (t.cell == uni.cells[0]) t.cell = odd;
  uni.cells[0] = odd;
  std::ofstream(tmp / "table1.tex") << latex_table(table_of(uni));
  std::ofstream(tmp / "table3.tex") << latex_table(table_of(testing::grouped_study()));
  const std::string cmd = "cd " + tmp.string() + " && pdflatex -interaction=nonstopmode -halt-on-error minimal.tex >/dev/null";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_TRUE(fs::exists(tmp / "minimal.pdf"));
  // Wide tables are scaled to the text width: nothing sticks out of a portrait page.
  std::ifstream log(tmp / "minimal.log");
  std::stringstream ls;
  ls << log.rdbuf();
  EXPECT_EQ(ls.str().find("Overfull \\hbox"), std::string::npos) << ls.str();
  fs::remove_all(tmp);
}

}  // namespace
}  // namespace erts::reports
