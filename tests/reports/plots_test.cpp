#include "reports/plots.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "fixture.hpp"
#include "png_ink.hpp"
#include "reports/curves.hpp"
#include "reports/table.hpp"

namespace erts::reports {
namespace {
namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("erts_plots_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A learning curve of eval_return named `name`.
PlotSpec eval_return_curve(const std::string& name) {
  PlotSpec p;
  p.kind = PlotSpec::Kind::learning_curve;
  p.curve = "eval_return";
  p.name = name;
  return p;
}

bool is_png(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  char magic[8] = {};
  f.read(magic, 8);
  return f && std::string(magic + 1, 3) == "PNG" && fs::file_size(p) > 1000;
}

TEST(Curves, BandsAreMeansOverSeedsOnTheEvalGrid) {
  const StudyResults r = testing::small_study();
  const auto bands = curve_bands(trials_in_design_order(r), "eval_return");
  ASSERT_EQ(bands.size(), 3u);  // the failed Anneal seed contributes nothing
  EXPECT_EQ(bands[0].label, "Fixed tau=0.1");
  EXPECT_EQ(bands[0].x, (std::vector<double>{500, 1000, 1500, 2000}));
  EXPECT_DOUBLE_EQ(bands[0].mean[0], 50);   // (50 + 60 + 40) / 3
  EXPECT_DOUBLE_EQ(bands[0].lo[0], 40);     // three seeds: CI = [min, max]
  EXPECT_DOUBLE_EQ(bands[0].hi[0], 60);
  EXPECT_EQ(bands[2].seeds[0], 2);
}

// x: episodes: each point at its index, the seeds' values averaged in equal bins of episodes
// (at most 200) over the longest run.
TEST(Curves, ByIndexThePointsAreEpisodesInEqualBins) {
  StudyResults r = testing::small_study();
  auto& a = r.trials[0].log.series("return");  // 3 episodes
  a.add(300, 10);
  a.add(700, 20);
  a.add(900, 40);
  auto& b = r.trials[1].log.series("return");  // 2 episodes
  b.add(400, 30);
  b.add(1200, 50);
  std::vector<const TrialResult*> cell = {&r.trials[0], &r.trials[1]};
  const auto bands = curve_bands(cell, "return", true);
  ASSERT_EQ(bands.size(), 1u);
  EXPECT_EQ(bands[0].x, (std::vector<double>{1, 2, 3}));  // 3 bins of one episode
  EXPECT_DOUBLE_EQ(bands[0].mean[0], 20);  // episode 1: 10 and 30
  EXPECT_DOUBLE_EQ(bands[0].mean[1], 35);  // episode 2: 20 and 50
  EXPECT_DOUBLE_EQ(bands[0].mean[2], 40);  // episode 3: seed 0 alone
  EXPECT_EQ(bands[0].seeds[2], 1);
  // 1,000 episodes: 200 bins of 5
  auto& c = r.trials[2].log.series("return");
  for (int i = 0; i < 1000; ++i) c.add(10.0 * i, i);
  const auto many = curve_bands({&r.trials[2]}, "return", true);
  ASSERT_EQ(many.size(), 1u);
  ASSERT_EQ(many[0].x.size(), 200u);
  EXPECT_EQ(many[0].x[0], 5);
  EXPECT_DOUBLE_EQ(many[0].mean[0], 2);  // episodes 1-5 hold 0..4
}

TEST(Curves, EpisodeCurvesAreBinnedOnTheEvalGrid) {
  StudyResults r = testing::small_study();
  // seed 0 episodes end at 300, 700, 900 steps; seed 1 at 400 and 1200
  auto& a = r.trials[0].log.series("return");
  a.add(300, 10);
  a.add(700, 20);
  a.add(900, 40);
  auto& b = r.trials[1].log.series("return");
  b.add(400, 30);
  b.add(1200, 50);
  std::vector<const TrialResult*> cell = {&r.trials[0], &r.trials[1]};
  const auto bands = curve_bands(cell, "return");
  ASSERT_EQ(bands.size(), 1u);
  // bins (-inf, 500], (500, 1000], (1000, 1500]: seed means {10, 30}, {30}, {50}
  EXPECT_EQ(bands[0].x, (std::vector<double>{500, 1000, 1500}));
  EXPECT_DOUBLE_EQ(bands[0].mean[0], 20);
  EXPECT_DOUBLE_EQ(bands[0].mean[1], 30);
  EXPECT_DOUBLE_EQ(bands[0].mean[2], 50);
  EXPECT_EQ(bands[0].seeds[1], 1);
}

TEST(Curves, SweepPointsPerNumericLevel) {
  const StudyResults r = testing::sweep_study();
  const auto pts = sweep_points(trials_in_design_order(r), parse_metric("peak(eval_return)"), "kappa");
  ASSERT_EQ(pts.size(), 3u);
  EXPECT_EQ(pts[0].x, 0.5);
  EXPECT_EQ(pts[2].x, 2);
  // kappa = 0.5, seed s: peak = max(100, 200 + 10 s, 250 - 5 s) = 250, 245, 240
  EXPECT_DOUBLE_EQ(pts[0].mean, (250 + 245 + 240) / 3.0);
  EXPECT_EQ(pts[0].n, 3);
  StudyResults bad = r;
  bad.trials[0].factors["kappa"] = "small";
  EXPECT_THROW(sweep_points(trials_in_design_order(bad), parse_metric("peak(eval_return)"), "kappa"),
               std::invalid_argument);
}

std::string erts_test_slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

class Plots : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!gnuplot_available()) GTEST_SKIP() << "gnuplot is not installed";
  }
};

TEST_F(Plots, LearningCurveAndTraceProducePngs) {
  const StudyResults r = testing::small_study();
  const fs::path d = fresh_dir("lc");
  PlotSpec lc = eval_return_curve("learning_curve_eval_return");
  auto out = write_plot(r, lc, d.string());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].error, "");
  EXPECT_TRUE(is_png(d / out[0].png));
  EXPECT_TRUE(fs::exists(d / "learning_curve_eval_return.dat"));
  EXPECT_TRUE(fs::exists(d / "learning_curve_eval_return.gp"));

  PlotSpec tr;
  tr.kind = PlotSpec::Kind::trace;
  tr.curve = "tau";
  tr.beside = "signal";
  tr.name = "trace_tau";
  out = write_plot(r, tr, d.string());
  EXPECT_EQ(out[0].error, "");
  EXPECT_TRUE(is_png(d / "trace_tau.png"));

  PlotSpec by_episode = lc;
  by_episode.x_episodes = true;
  by_episode.name = "by_episode";
  out = write_plot(r, by_episode, d.string());
  EXPECT_EQ(out[0].error, "");
  EXPECT_TRUE(is_png(d / "by_episode.png"));
  EXPECT_NE(erts_test_slurp(d / "by_episode.gp").find("set xlabel \"episodes\""), std::string::npos);

  PlotSpec missing = lc;
  missing.curve = "no_such_curve";
  missing.name = "missing";
  out = write_plot(r, missing, d.string());
  EXPECT_NE(out[0].error.find("no_such_curve"), std::string::npos);
  fs::remove_all(d);
}

// A cell has the same colour in every plot of a study (its place in the design order), none is
// gnuplot's default yellow, and a long legend goes below the plot.
TEST_F(Plots, ColoursFollowTheCellAcrossPlotsAndLongLegendsGoBelow) {
  StudyResults r = testing::small_study();
  const fs::path d = fresh_dir("colours");
  PlotSpec all;
  all.kind = PlotSpec::Kind::learning_curve;
  all.curve = "eval_return";
  all.name = "all";
  PlotSpec last = all;
  last.name = "last";
  last.cells = {r.cells[2]};  // the third cell alone: still the third colour
  write_plot(r, all, d.string());
  write_plot(r, last, d.string());
  const std::string gp_all = erts_test_slurp(d / "all.gp"), gp_last = erts_test_slurp(d / "last.gp");
  auto colour_of = [](const std::string& gp, const std::string& label) {
    const auto t = gp.find("title \"" + label + "\"");
    if (t == std::string::npos) return std::string("?");
    const auto lc = gp.rfind("lc rgb \"", t);
    return gp.substr(lc + 8, 7);
  };
  EXPECT_EQ(colour_of(gp_all, r.cells[2]), colour_of(gp_last, r.cells[2]));
  EXPECT_NE(colour_of(gp_all, r.cells[0]), colour_of(gp_all, r.cells[2]));
  EXPECT_EQ(gp_all.find("#F0E442"), std::string::npos);
  EXPECT_EQ(gp_all.find(" lc 5 "), std::string::npos);
  EXPECT_NE(gp_all.find("set key outside right top"), std::string::npos);

  // Below the plot, with a bottom margin for the x label and the key's rows, so that the
  // key's box leaves the x label clear: in two columns, one row (2 cells), two (4) and three
  // (5); labels too long for two columns in one, a row each.
  struct Case {
    std::size_t cells;
    std::string suffix;
    const char* key;
  };
  const std::vector<Case> cases = {
      {2, " of thirty characters", "maxcols 2\nset bmargin 6\n"},
      {4, " of thirty characters", "maxcols 2\nset bmargin 7\n"},
      {5, " of thirty characters", "maxcols 2\nset bmargin 8\n"},
      {2, " with a variant name long enough to crowd the plot", "maxcols 1\nset bmargin 7\n"},
      {4, " with a variant name long enough to crowd the plot", "maxcols 1\nset bmargin 9\n"}};
  const StudyResults base = testing::small_study();
  for (const Case& c : cases) {
    SCOPED_TRACE(std::to_string(c.cells) + " cells," + c.suffix);
    StudyResults some = base;
    some.cells.clear();
    some.trials.clear();
    for (std::size_t i = 0; i < c.cells; ++i) {
      const std::string& from = base.cells[i % base.cells.size()];
      some.cells.push_back(from + " " + std::to_string(i) + c.suffix);
      for (const auto& t : base.trials)
        if (t.cell == from) {
          some.trials.push_back(t);
          some.trials.back().cell = some.cells.back();
        }
    }
    write_plot(some, all, d.string());
    EXPECT_NE(erts_test_slurp(d / "all.gp")
                  .find(std::string("set key outside center bottom horizontal box ") + c.key),
              std::string::npos);
    EXPECT_EQ(testing::legend_clear_of_x_label(d / "all.png"), "");
    EXPECT_EQ(testing::ink_on_edges(d / "all.png"), "");
  }
  fs::remove_all(d);
}

// Env steps reaching 10,000 are drawn in thousands, 10^6 in millions (not gnuplot's "4.5e+06"),
// the label saying so; the .dat keeps the exact steps.
TEST_F(Plots, LongAxesAreDrawnInThousandsOrMillions) {
  StudyResults r = testing::small_study();
  const fs::path d = fresh_dir("xscale");
  PlotSpec lc = eval_return_curve("lc");
  write_plot(r, lc, d.string());
  std::string gp = erts_test_slurp(d / "lc.gp");
  EXPECT_NE(gp.find("set xlabel \"env steps\"\n"), std::string::npos) << gp;
  EXPECT_NE(gp.find("using 1:2 with lines"), std::string::npos) << gp;

  for (auto& t : r.trials)
    if (t.log.curves().count("eval_return"))
      for (double& x : t.log.series("eval_return").x) x *= 2500;  // up to 5,000,000
  write_plot(r, lc, d.string());
  gp = erts_test_slurp(d / "lc.gp");
  EXPECT_NE(gp.find("set xlabel \"env steps (millions)\"\n"), std::string::npos) << gp;
  EXPECT_NE(gp.find("using ($1/1000000):3:4 with filledcurves"), std::string::npos) << gp;
  EXPECT_NE(gp.find("using ($1/1000000):2 with lines"), std::string::npos) << gp;
  EXPECT_EQ(gp.find("using 1:"), std::string::npos) << gp;
  EXPECT_NE(erts_test_slurp(d / "lc.dat").find("\n5000000 "), std::string::npos);
  EXPECT_TRUE(is_png(d / "lc.png"));

  lc.xlabel = "agent steps (2 frames each)";
  for (auto& t : r.trials)
    if (t.log.curves().count("eval_return"))
      for (double& x : t.log.series("eval_return").x) x /= 100;  // up to 50,000
  write_plot(r, lc, d.string());
  gp = erts_test_slurp(d / "lc.gp");
  EXPECT_NE(gp.find("set xlabel \"agent steps (2 frames each), thousands\"\n"), std::string::npos) << gp;
  EXPECT_NE(gp.find("using ($1/1000):2 with lines"), std::string::npos) << gp;
  fs::remove_all(d);
}

// A long title is wrapped at spaces into lines of at most 80 characters (gnuplot's "\n" inside
// the quoted title); a short one is left on one line.
TEST_F(Plots, LongTitlesWrapAtEightyCharacters) {
  StudyResults r = testing::small_study();
  const fs::path d = fresh_dir("title");
  PlotSpec lc = eval_return_curve("lc");
  write_plot(r, lc, d.string());
  const std::string short_gp = erts_test_slurp(d / "lc.gp");
  const auto st = short_gp.find("set title \"");
  ASSERT_NE(st, std::string::npos);
  EXPECT_EQ(short_gp.substr(st, short_gp.find('\n', st) - st).find("\\n"), std::string::npos);

  r.title = "BipedalWalker-v3 within 5M env steps: PPO (RL Zoo settings) with and without \"per-state\" ERTS";
  write_plot(r, lc, d.string());
  const std::string gp = erts_test_slurp(d / "lc.gp");
  const auto t = gp.find("set title \"");
  ASSERT_NE(t, std::string::npos);
  const std::string line = gp.substr(t + 11, gp.find('\n', t) - t - 12);  // inside the quotes
  std::vector<std::string> parts;
  for (std::size_t a = 0;;) {
    const auto b = line.find("\\n", a);
    parts.push_back(line.substr(a, b == std::string::npos ? std::string::npos : b - a));
    if (b == std::string::npos) break;
    a = b + 2;
  }
  ASSERT_GE(parts.size(), 2u) << line;
  for (const auto& p : parts) EXPECT_LE(p.size(), 82u) << p;  // 80 + the two escaped quotes
  EXPECT_NE(line.find("\\\"per-state\\\""), std::string::npos) << line;
  EXPECT_EQ(parts[0].rfind("BipedalWalker-v3", 0), 0u);
  EXPECT_TRUE(is_png(d / "lc.png"));
  // Drawn, the title and the legend fit the canvas (nothing runs off an edge), for a long
  // title and for one of 200 characters with long cell labels (the legend below the plot).
  EXPECT_EQ(testing::ink_on_edges(d / "lc.png"), "");
  r.title = std::string(
      "The per-state ERTS stack on BipedalWalker-v3 with prioritized replay, GAE, an LSTM torso "
      "and the tau-coupled entropy bonus, 20,000 episodes of the hardcore variant, every seed");
  for (auto& t : r.trials) t.cell += " with a label long enough to send the legend below";
  write_plot(r, lc, d.string());
  EXPECT_EQ(testing::ink_on_edges(d / "lc.png"), "");
  EXPECT_EQ(testing::legend_clear_of_x_label(d / "lc.png"), "");
  fs::remove_all(d);
}

TEST_F(Plots, SweepWithMarkerAndSplit) {
  const StudyResults r = testing::sweep_study();
  const fs::path d = fresh_dir("sweep");
  PlotSpec p;
  p.kind = PlotSpec::Kind::sweep;
  p.metric = parse_metric("peak(eval_return)");
  p.param = "kappa";
  p.log_x = true;
  p.marker_metric = parse_metric("final(signal)");
  p.name = "sweep_peak";
  auto out = write_plot(r, p, d.string());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].error, "");
  EXPECT_TRUE(is_png(d / "sweep_peak.png"));
  p.split = "env.id";  // every trial is CartPole-v1 in the fixture: one file, level in its name
  out = write_plot(r, p, d.string());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].png, "sweep_peak_CartPole-v1.png");
  EXPECT_TRUE(is_png(d / out[0].png));
  fs::remove_all(d);
}

// `where` keeps only the trials at a level (as a table's where does); a sweep whose metric no
// seed ever reached at any level is reported as not drawn, with the reason, not handed to
// gnuplot (which fails on an all-undefined plot).
TEST_F(Plots, SweepWhereFiltersAndANeverReachedMetricIsNotDrawn) {
  const StudyResults r = testing::sweep_study();
  const fs::path d = fresh_dir("sweep_where");
  PlotSpec p;
  p.kind = PlotSpec::Kind::sweep;
  p.metric = parse_metric("peak(eval_return)");
  p.param = "kappa";
  p.name = "sweep_where";
  p.where = {{"kappa", "2"}};
  auto out = write_plot(r, p, d.string());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].error, "");
  std::ifstream dat(d / "sweep_where.dat");
  std::string line;
  int rows = 0;
  while (std::getline(dat, line))
    if (!line.empty() && line[0] != '#') ++rows;
  EXPECT_EQ(rows, 1) << "only the kappa = 2 level is kept";

  p.where.clear();
  p.metric = parse_metric("steps_to(eval_return > 100000)");
  p.name = "sweep_never";
  out = write_plot(r, p, d.string());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NE(out[0].error.find("no finite value at any kappa level"), std::string::npos)
      << out[0].error;
  EXPECT_FALSE(fs::exists(d / "sweep_never.png"));
  fs::remove_all(d);
}

}  // namespace
}  // namespace erts::reports
