// Factorial effects (reports/effects.hpp): the numerical rank against the alias algebra's
// textbook tables (the algebra itself: tests/study/alias_test.cpp), SuiteSparseQR against a dense
// column-pivoted QR, exact recovery of known effects, interval coverage over 1,000 synthetic
// studies, leave-one-out, short cells, and the emitters' goldens.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <unistd.h>

#include "reports/effects.hpp"
#include "reports/plots.hpp"
#include "reports/report.hpp"
#include "reports/spec.hpp"
#include "golden.hpp"
#include "png_ink.hpp"

namespace erts::reports {
namespace {

namespace fs = std::filesystem;
using testing::check_golden;
using testing::kGolden;

// Runs of a regular fraction: the basic factors in standard order, each generated factor
// g = product of its word (letters, A the first factor; in +-1 coding); level 1 is +1.
std::vector<std::vector<int>> fraction_runs(int k, const std::vector<std::pair<int, std::string>>& gens) {
  std::vector<int> basic;
  for (int i = 0; i < k; ++i)
    if (std::none_of(gens.begin(), gens.end(), [&](const auto& g) { return g.first == i; })) basic.push_back(i);
  std::vector<std::vector<int>> runs;
  for (int r = 0; r < (1 << basic.size()); ++r) {
    std::vector<int> lv(static_cast<std::size_t>(k), 0);
    for (std::size_t b = 0; b < basic.size(); ++b) lv[static_cast<std::size_t>(basic[b])] = (r >> b) & 1;
    for (const auto& [g, w] : gens) {
      int s = 1;
      for (int i = 0; i < k; ++i)
        if (w.find(static_cast<char>('A' + i)) != std::string::npos)
          s *= lv[static_cast<std::size_t>(i)] ? 1 : -1;
      lv[static_cast<std::size_t>(g)] = s > 0;
    }
    runs.push_back(lv);
  }
  return runs;
}

EffectsProblem two_level_problem(int k, const std::vector<std::vector<int>>& runs, int seeds) {
  EffectsProblem p;
  for (int i = 0; i < k; ++i) {
    p.factors.push_back(std::string("f") + static_cast<char>('a' + i));
    p.levels.push_back({"lo", "hi"});
  }
  for (int s = 0; s < seeds; ++s) p.seeds.push_back(std::to_string(s));
  for (const auto& r : runs)
    for (int s = 0; s < seeds; ++s) p.obs.push_back({r, s, 0.0});
  return p;
}

// y = mean + sum (E_w / 2) prod_{i in w} x_i + block + noise, x = +-1: the effect of word w
// (difference between level means of its +-1 product) is E_w.
void fill(EffectsProblem& p, const std::map<std::string, double>& effects, const std::vector<double>& block,
          double noise_sd, std::mt19937_64& rng) {
  std::normal_distribution<double> n01(0, 1);
  for (auto& o : p.obs) {
    double y = 10;
    for (const auto& [w, e] : effects) {
      double x = 1;
      for (char c : w) x *= o.level[static_cast<std::size_t>(c - 'A')] ? 1 : -1;
      y += 0.5 * e * x;
    }
    o.y = y + block[static_cast<std::size_t>(o.seed)] + noise_sd * n01(rng);
  }
}

const Effect& find(const EffectsResult& r, const std::string& word) {
  for (const Effect& e : r.effects)
    if (e.word == word) return e;
  throw std::runtime_error("no effect " + word);
}

TEST(Effects, NumericalRankAgreesWithTheAlgebra) {
  const int seeds = 3;
  {  // 2^(6-1) I = ABCDEF, order 2: 1 + 6 + 15 estimable +-1 columns; order 3 adds 10 pairs.
    auto p = two_level_problem(6, fraction_runs(6, {{5, "ABCDE"}}), seeds);
    std::mt19937_64 rng(1);
    fill(p, {{"A", 1.0}, {"BC", 0.5}}, {0, 0.3, -0.2}, 0.1, rng);
    const EffectsResult r2 = analyse_effects(p, 2);
    EXPECT_EQ(r2.rank, 1 + 6 + 15 + seeds - 1);
    for (const Effect& e : r2.effects) EXPECT_TRUE(e.estimable) << e.word;
    const EffectsResult r3 = analyse_effects(p, 3);
    EXPECT_EQ(r3.rank, 32 + seeds - 1);
    int three = 0;
    for (const Effect& e : r3.effects) {
      if (e.word.size() < 3) {
        EXPECT_TRUE(e.estimable) << e.word;
        continue;
      }
      ++three;
      EXPECT_FALSE(e.estimable) << e.word;
      // ABC is aliased with exactly its complement DEF.
      std::string complement;
      for (char c = 'A'; c <= 'F'; ++c)
        if (e.word.find(c) == std::string::npos) complement += c;
      EXPECT_EQ(e.status, "aliased with " + complement) << e.word;
    }
    EXPECT_EQ(three, 20);
  }
  {  // 2^(6-2) E = ABC, F = BCD, order 2: 1 + 6 + 7 classes; every two-way is aliased.
    auto p = two_level_problem(6, fraction_runs(6, {{4, "ABC"}, {5, "BCD"}}), seeds);
    std::mt19937_64 rng(2);
    fill(p, {{"A", 1.0}, {"D", -2.0}}, {0, 0.3, -0.2}, 0.1, rng);
    const EffectsResult r = analyse_effects(p, 2);
    EXPECT_EQ(r.rank, 1 + 6 + 7 + seeds - 1);
    const std::map<std::string, std::string> aliased = {
        {"AB", "CE"}, {"CE", "AB"}, {"AC", "BE"}, {"BE", "AC"}, {"AD", "EF"}, {"EF", "AD"},
        {"AE", "BC, DF"}, {"BC", "AE, DF"}, {"DF", "AE, BC"}, {"AF", "DE"}, {"DE", "AF"},
        {"BD", "CF"}, {"CF", "BD"}, {"BF", "CD"}, {"CD", "BF"}};
    for (const Effect& e : r.effects) {
      if (e.word.size() == 1) {
        EXPECT_TRUE(e.estimable) << e.word;
        continue;
      }
      EXPECT_FALSE(e.estimable) << e.word;
      EXPECT_EQ(e.status, "aliased with " + aliased.at(e.word)) << e.word;
    }
    EXPECT_NEAR(find(r, "A").estimate, 1.0, 0.2);
    EXPECT_NEAR(find(r, "D").estimate, -2.0, 0.2);
    // Main effects' higher-order aliases are listed, every length (I = ABCE = ADEF = BCDF:
    // A = BCE = DEF = ABCDF), shortest first.
    EXPECT_EQ(find(r, "A").aliases, (std::vector<std::string>{"BCE", "DEF", "ABCDF"}));
    EXPECT_EQ(find(r, "AB").aliases, (std::vector<std::string>{"ACDF", "BDEF"}));
  }
  {  // 2^(6-1) F = ABCDE (resolution VI, walker_half_fraction.yaml's design): nothing of order
     // 2 is aliased, and the five-factor aliases are named (A = BCDEF, AB = CDEF).
    auto p = two_level_problem(6, fraction_runs(6, {{5, "ABCDE"}}), seeds);
    std::mt19937_64 rng(4);
    fill(p, {{"A", 1.0}}, {0, 0.3, -0.2}, 0.1, rng);
    const EffectsResult r = analyse_effects(p, 2);
    EXPECT_EQ(r.alias_max_len, 6);
    for (const Effect& e : r.effects) {
      EXPECT_TRUE(e.estimable) << e.word;
      std::string complement;
      for (char c = 'A'; c <= 'F'; ++c)
        if (e.word.find(c) == std::string::npos) complement += c;
      EXPECT_EQ(e.aliases, (std::vector<std::string>{complement})) << e.word;
    }
    std::ostringstream md;
    md << markdown_effects(r);
    EXPECT_NE(md.str().find("| BCDEF |"), std::string::npos) << md.str();
    EXPECT_NE(md.str().find("Higher-order aliases: interactions whose"), std::string::npos);
  }
}

TEST(Effects, RankDeficientDesignReportsExactlyTheAliasedSet) {
  // 2^(3-1), C = AB (resolution III) with two-way interactions asked for: A = BC, B = AC,
  // C = AB, nothing else. Then 2^(4-1), D = ABC: only the two-way pairs.
  auto p = two_level_problem(3, fraction_runs(3, {{2, "AB"}}), 4);
  std::mt19937_64 rng(3);
  fill(p, {{"A", 1.0}}, {0, 1, 2, 3}, 0.1, rng);
  const EffectsResult r = analyse_effects(p, 2);
  std::map<std::string, std::string> status;
  for (const Effect& e : r.effects) status[e.word] = e.estimable ? "estimable" : e.status;
  EXPECT_EQ(status, (std::map<std::string, std::string>{{"A", "aliased with BC"}, {"B", "aliased with AC"},
                                                        {"C", "aliased with AB"}, {"AB", "aliased with C"},
                                                        {"AC", "aliased with B"}, {"BC", "aliased with A"}}));
  auto q = two_level_problem(4, fraction_runs(4, {{3, "ABC"}}), 4);
  fill(q, {{"A", 1.0}}, {0, 1, 2, 3}, 0.1, rng);
  const EffectsResult rq = analyse_effects(q, 2);
  std::set<std::string> not_estimable;
  for (const Effect& e : rq.effects)
    if (!e.estimable) not_estimable.insert(e.word + ": " + e.status);
  EXPECT_EQ(not_estimable, (std::set<std::string>{"AB: aliased with CD", "CD: aliased with AB", "AC: aliased with BD",
                                                  "BD: aliased with AC", "AD: aliased with BC", "BC: aliased with AD"}));
  // A 2^3 missing the cell +++ (7 cells): with two-way interactions (7 parameters) every
  // effect is estimable; with the three-way as well (8) the lost direction is that cell's row
  // of the Hadamard matrix, which involves every effect: none is estimable, none is aliased
  // with another, and none is printed as a number.
  auto m = two_level_problem(3, fraction_runs(3, {}), 3);
  m.obs.erase(std::remove_if(m.obs.begin(), m.obs.end(), [](const EffectsProblem::Obs& o) {
                return o.level == std::vector<int>{1, 1, 1};
              }), m.obs.end());
  fill(m, {{"A", 1.0}}, {0, 1, 2}, 0.1, rng);
  const EffectsResult m2 = analyse_effects(m, 2);
  EXPECT_FALSE(m2.one_factor_at_a_time);
  for (const Effect& e : m2.effects) EXPECT_TRUE(e.estimable) << e.word;
  const EffectsResult m3 = analyse_effects(m, 3);
  EXPECT_EQ(m3.rank, 7 + 2);
  ASSERT_EQ(m3.effects.size(), 7u);
  for (const Effect& e : m3.effects) {
    EXPECT_FALSE(e.estimable) << e.word;
    EXPECT_EQ(e.status, "not estimable from this design") << e.word;
  }
  EXPECT_EQ(markdown_effects(m3).find("| fa | A | hi - lo | not estimable from this design |") != std::string::npos, true)
      << markdown_effects(m3);
}

TEST(Effects, SparseEqualsDenseColumnPivotedQR) {
  std::mt19937_64 rng(4);
  std::vector<EffectsProblem> problems;
  problems.push_back(two_level_problem(6, fraction_runs(6, {{4, "ABC"}, {5, "BCD"}}), 5));
  problems.push_back(two_level_problem(5, fraction_runs(5, {{4, "ABCD"}}), 4));
  problems.push_back(two_level_problem(4, fraction_runs(4, {}), 3));
  problems.back().obs.erase(problems.back().obs.begin() + 5, problems.back().obs.begin() + 9);  // unbalanced
  {  // multi-level: 3 x 2 x 2 full factorial, 3 seeds, one trial missing
    EffectsProblem p;
    p.factors = {"width", "lr", "loss"};
    p.levels = {{"32", "64", "128"}, {"3e-4", "1e-3"}, {"huber", "mse"}};
    p.seeds = {"0", "1", "2"};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 2; ++b)
        for (int c = 0; c < 2; ++c)
          for (int s = 0; s < 3; ++s)
            if (!(a == 2 && b == 1 && c == 0 && s == 1)) p.obs.push_back({{a, b, c}, s, 0.0});
    problems.push_back(p);
  }
  std::normal_distribution<double> n01(0, 1);
  for (auto& p : problems) {
    for (auto& o : p.obs) o.y = 3 * o.level[0] - 2.0 * o.level[1] * o.level[0] + 0.5 * o.seed + n01(rng);
    for (int order : {1, 2, 3}) {
      const EffectsResult s = analyse_effects(p, order, EffectsSpec::Ci::t, 1000, Solver::spqr);
      const EffectsResult d = analyse_effects(p, order, EffectsSpec::Ci::t, 1000, Solver::dense_colpiv);
      ASSERT_EQ(s.rank, d.rank) << "order " << order;
      ASSERT_EQ(s.effects.size(), d.effects.size());
      EXPECT_NEAR(s.ss_resid, d.ss_resid, 1e-8 * (1 + d.ss_total));
      for (std::size_t i = 0; i < s.effects.size(); ++i) {
        const Effect& a = s.effects[i];
        const Effect& b = d.effects[i];
        EXPECT_EQ(a.estimable, b.estimable) << a.word << " order " << order;
        EXPECT_EQ(a.status, b.status) << a.word;
        if (a.estimable && b.estimable) {
          EXPECT_NEAR(a.estimate, b.estimate, 1e-9) << a.word << " order " << order;
          EXPECT_NEAR(a.se, b.se, 1e-9) << a.word;
          EXPECT_NEAR(a.ss, b.ss, 1e-8 * (1 + d.ss_total)) << a.word;
        }
      }
    }
  }
}

TEST(Effects, NoiseFreeDataGiveTheTrueEffectsExactly) {
  // Multi-level full factorial: y = 1 + m_width + m_loss + interaction + block.
  EffectsProblem p;
  p.factors = {"width", "loss"};
  p.levels = {{"32", "64", "128"}, {"huber", "mse"}};
  p.seeds = {"0", "1", "2", "3"};
  const double width[] = {0, 2, 5}, loss[] = {0, -1}, inter[3][2] = {{0, 0}, {0, 0}, {0, 3}};
  const double block[] = {0, 0.5, -0.25, 1};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 2; ++b)
      for (int s = 0; s < 4; ++s) p.obs.push_back({{a, b}, s, 1 + width[a] + loss[b] + inter[a][b] + block[s]});
  const EffectsResult r = analyse_effects(p, 2);
  ASSERT_EQ(r.effects.size(), 2u + 1u + 2u);
  // Main effects are differences of marginal means: width 128 - 32 = 5 + (3 / 2) (the
  // interaction averaged over loss); loss mse - huber = -1 + 3 / 3.
  EXPECT_EQ(r.effects[0].contrast, "64 - 32");
  EXPECT_NEAR(r.effects[0].estimate, 2, 1e-10);
  EXPECT_NEAR(r.effects[1].estimate, 5 + 1.5, 1e-10);
  EXPECT_NEAR(r.effects[2].estimate, -1 + 1, 1e-10);
  EXPECT_EQ(r.effects[3].contrast, "(64 - 32) x (mse - huber)");
  EXPECT_NEAR(r.effects[3].estimate, 0, 1e-10);
  EXPECT_NEAR(r.effects[4].estimate, 3.0 / 2, 1e-10);  // (m_ab - m_a0 - m_0b + m_00) / 2
  EXPECT_LT(r.ss_resid, 1e-18);
}

TEST(Effects, LeaveOneOutGivesMainEffectsAgainstTheBaseOnly) {
  EffectsProblem p;
  p.factors = {"lstm", "per", "entropy"};
  p.levels = {{"on", "off"}, {"on", "off"}, {"on", "off"}};
  p.seeds = {"0", "1", "2"};
  const double drop[] = {-10, -4, 2};
  for (int s = 0; s < 3; ++s) {
    p.obs.push_back({{0, 0, 0}, s, 100.0 + s});
    for (int f = 0; f < 3; ++f) {
      std::vector<int> lv = {0, 0, 0};
      lv[static_cast<std::size_t>(f)] = 1;
      p.obs.push_back({lv, s, 100.0 + s + drop[f]});
    }
  }
  const EffectsResult r = analyse_effects(p, 2);
  EXPECT_TRUE(r.one_factor_at_a_time);
  EXPECT_EQ(r.order, 1);
  ASSERT_EQ(r.effects.size(), 6u);
  for (int f = 0; f < 3; ++f) {
    EXPECT_TRUE(r.effects[static_cast<std::size_t>(f)].estimable);
    EXPECT_NEAR(r.effects[static_cast<std::size_t>(f)].estimate, drop[f], 1e-10);
  }
  for (std::size_t i = 3; i < 6; ++i) {
    EXPECT_FALSE(r.effects[i].estimable);
    EXPECT_EQ(r.effects[i].status, "not estimable from this design (one factor at a time)");
  }
  ASSERT_FALSE(r.notes.empty());
  EXPECT_NE(r.notes.back().find("interactions are not estimable from this design"), std::string::npos);
}

TEST(Effects, LeaveOneOutStudyFromTheStore) {
  // A leave-one-out study as the store holds it: cell "full" (every factor on) and one cell per
  // factor off, 3 seeds, one cell's seed failed.
  StudyResults r;
  r.study = "loo";
  r.cells = {"full", "lstm=off", "per=off"};
  const std::map<std::string, std::map<std::string, std::string>> levels = {
      {"full", {{"lstm", "on"}, {"per", "on"}}}, {"lstm=off", {{"lstm", "off"}, {"per", "on"}}},
      {"per=off", {{"lstm", "on"}, {"per", "off"}}}};
  const std::map<std::string, double> value = {{"full", 100}, {"lstm=off", 80}, {"per=off", 95}};
  for (const std::string& c : r.cells)
    for (std::uint64_t s = 0; s < 3; ++s) {
      TrialResult t;
      t.cell = c;
      t.cell_id = c;
      t.trial_id = c + std::to_string(s);
      t.seed = s;
      t.factors = levels.at(c);
      t.status = c == "per=off" && s == 1 ? "failed" : "done";
      t.log.series("eval_return").add(500, value.at(c) + static_cast<double>(s));
      r.trials.push_back(t);
    }
  EffectsSpec spec;
  spec.metrics = {parse_metric("peak(eval_return)")};
  const auto all = analyse_study_effects(r, spec);
  ASSERT_EQ(all.size(), 1u);
  const EffectsResult& e = all[0];
  EXPECT_TRUE(e.one_factor_at_a_time);
  ASSERT_EQ(e.effects.size(), 3u);
  EXPECT_EQ(e.effects[0].name, "lstm");
  EXPECT_EQ(e.effects[0].contrast, "off - on");
  EXPECT_NEAR(e.effects[0].estimate, -20, 1e-9);
  EXPECT_NEAR(e.effects[1].estimate, -5, 1e-9);
  EXPECT_EQ(e.effects[2].status, "not estimable from this design (one factor at a time)");
  EXPECT_EQ(e.short_cells, (std::vector<std::string>{"per=off: 2/3 seeds analysed (missing seed 1)"}));
  const std::string md = markdown_effects(e);
  EXPECT_NE(md.find("interactions are not estimable from this design"), std::string::npos);
  EXPECT_EQ(md.find("| lstm x per | AB | (off - on) x (off - on) | not estimable from this design (one factor at a time) |") !=
                std::string::npos, true) << md;
}

TEST(Effects, NinetyFivePercentIntervalsCoverTheTrueEffects) {
  // 1,000 synthetic studies: 2^(5-1) resolution V (E = ABCD), 4 seeds, random main effects,
  // two-way interactions and seed blocks, Gaussian noise; 15 effects each.
  std::mt19937_64 rng(20261217);
  std::normal_distribution<double> n01(0, 1);
  const auto runs = fraction_runs(5, {{4, "ABCD"}});
  int covered = 0, total = 0;
  for (int inst = 0; inst < 1000; ++inst) {
    auto p = two_level_problem(5, runs, 4);
    std::map<std::string, double> truth;
    for (int i = 0; i < 5; ++i) {
      truth[std::string(1, static_cast<char>('A' + i))] = 2 * n01(rng);
      for (int j = i + 1; j < 5; ++j)
        truth[std::string(1, static_cast<char>('A' + i)) + static_cast<char>('A' + j)] = n01(rng);
    }
    std::vector<double> block(4);
    for (double& b : block) b = 3 * n01(rng);
    fill(p, truth, block, 0.5 + std::fabs(n01(rng)), rng);
    const EffectsResult r = analyse_effects(p, 2);
    ASSERT_EQ(r.df, 64 - (1 + 5 + 10 + 3));
    for (const Effect& e : r.effects) {
      ASSERT_TRUE(e.estimable) << e.word;
      const double t = truth.at(e.word);
      covered += e.ci_lo <= t && t <= e.ci_hi;
      ++total;
    }
  }
  const double rate = static_cast<double>(covered) / total;
  std::printf("coverage of the 95%% t-intervals: %d / %d = %.4f\n", covered, total, rate);
  EXPECT_GE(rate, 0.93);
  EXPECT_LE(rate, 0.97);
}

// The seed bootstrap's coverage (not run by default: 300 studies x 300 refits; run with
// --gtest_also_run_disabled_tests). 2^3 full factorial, 20 seeds (the fewest `ci: auto`
// bootstraps), heavy seed blocks, Gaussian noise.
TEST(Effects, DISABLED_SeedBootstrapCoverage) {
  std::mt19937_64 rng(99);
  std::normal_distribution<double> n01(0, 1);
  int covered = 0, total = 0;
  for (int inst = 0; inst < 300; ++inst) {
    auto p = two_level_problem(3, fraction_runs(3, {}), 20);
    std::map<std::string, double> truth = {{"A", n01(rng)}, {"B", n01(rng)}, {"C", n01(rng)},
                                           {"AB", n01(rng)}, {"AC", n01(rng)}, {"BC", n01(rng)}};
    std::vector<double> block(20);
    for (double& b : block) b = 3 * n01(rng);
    fill(p, truth, block, 1.0, rng);
    const EffectsResult r = analyse_effects(p, 2, EffectsSpec::Ci::bootstrap, 300);
    for (const Effect& e : r.effects) {
      covered += e.ci_lo <= truth.at(e.word) && truth.at(e.word) <= e.ci_hi;
      ++total;
    }
  }
  std::printf("coverage of the 95%% seed-bootstrap intervals (20 seeds): %d / %d = %.4f\n", covered, total,
              static_cast<double>(covered) / total);
}

TEST(Effects, BootstrapIsDeterministicAndSaysSo) {
  auto p = two_level_problem(3, fraction_runs(3, {}), 20);
  std::mt19937_64 rng(5);
  std::vector<double> block(20);
  for (double& b : block) b = std::normal_distribution<double>(0, 1)(rng);
  fill(p, {{"A", 2.0}, {"AB", 1.0}}, block, 0.5, rng);
  const EffectsResult a = analyse_effects(p, 2, EffectsSpec::Ci::automatic, 200);
  const EffectsResult b = analyse_effects(p, 2, EffectsSpec::Ci::automatic, 200);
  EXPECT_EQ(a.ci_method.rfind("seed bootstrap: 200 resamples", 0), 0u) << a.ci_method;
  EXPECT_EQ(markdown_effects(a), markdown_effects(b));
  EXPECT_LT(find(a, "A").ci_lo, 2.0 + 0.5);
  EXPECT_GT(find(a, "A").ci_hi, 2.0 - 0.5);
  const EffectsResult t = analyse_effects(two_level_problem(3, fraction_runs(3, {}), 5), 2, EffectsSpec::Ci::automatic);
  EXPECT_NE(t.ci_method.find("t-intervals from the block model"), std::string::npos);
  EXPECT_NE(t.ci_method.find("5 seeds: fewer than 20"), std::string::npos);
}

TEST(Effects, TQuantileMatchesTables) {
  EXPECT_NEAR(t_quantile(0.975, 1), 12.7062, 1e-3);
  EXPECT_NEAR(t_quantile(0.975, 10), 2.2281, 1e-4);
  EXPECT_NEAR(t_quantile(0.975, 45), 2.0141, 1e-4);
  EXPECT_NEAR(normal_quantile(0.975), 1.95996, 1e-5);
}

// A small study for the goldens: 2^(4-1) D = ABC (or the full 2^4), 3 seeds, one trial
// failed, known effects; two-way interactions asked for, so the half fraction shows its
// aliased pairs.
StudyResults golden_study(bool half = true) {
  StudyResults r;
  r.study = "effects-golden";
  r.title = "Effects golden study";
  const auto runs = half ? fraction_runs(4, {{3, "ABC"}}) : fraction_runs(4, {});
  const char* names[] = {"agent.lr", "torso.width", "agent.train_freq", "agent.huber_delta"};
  const char* lv[4][2] = {{"3e-4", "1e-3"}, {"32", "64"}, {"1", "4"}, {"0", "1"}};
  std::mt19937_64 rng(6);
  std::normal_distribution<double> n01(0, 1);
  for (const auto& run : runs) {
    std::string label;
    std::map<std::string, std::string> f;
    for (int i = 0; i < 4; ++i) {
      label += std::string(i ? "," : "") + names[i] + "=" + lv[i][run[static_cast<std::size_t>(i)]];
      f[names[i]] = lv[i][run[static_cast<std::size_t>(i)]];
    }
    r.cells.push_back(label);
    for (std::uint64_t s = 0; s < 3; ++s) {
      TrialResult t;
      t.cell = label;
      t.cell_id = label;
      t.trial_id = label + "/" + std::to_string(s);
      t.seed = s;
      t.factors = f;
      t.status = run[0] == 1 && run[1] == 1 && run[2] == 1 && s == 2 ? "failed" : "done";
      const double x[4] = {run[0] ? 1.0 : -1.0, run[1] ? 1.0 : -1.0, run[2] ? 1.0 : -1.0, run[3] ? 1.0 : -1.0};
      const double y = 1.0 + 0.3 * x[0] - 0.1 * x[3] + 0.05 * x[0] * x[1] + 0.02 * static_cast<double>(s) +
                       0.01 * n01(rng);
      t.log.series("tau").add(1000, y);
      r.trials.push_back(t);
    }
  }
  r.metrics = {"final(tau)"};
  r.report = {{"effects", {{"order", 2}, {"interaction_plots", 1}}}, {"plots", nlohmann::json::array()}};
  return r;
}

TEST(Effects, EmitterGoldens) {
  const StudyResults r = golden_study();
  const ReportSpec spec = parse_report_spec(r.metrics, r.report);
  ASSERT_TRUE(spec.effects.has_value());
  const auto all = analyse_study_effects(r, *spec.effects);
  ASSERT_EQ(all.size(), 1u);
  const EffectsResult& e = all[0];
  EXPECT_EQ(e.factors, (std::vector<std::string>{"agent.lr", "torso.width", "agent.train_freq", "agent.huber_delta"}));
  ASSERT_EQ(e.short_cells.size(), 1u);
  EXPECT_EQ(e.short_cells[0], "agent.lr=1e-3,torso.width=64,agent.train_freq=4,agent.huber_delta=1: 2/3 seeds "
                              "analysed (missing seed 2)");
  EXPECT_NEAR(find(e, "A").estimate, 0.6, 0.05);
  EXPECT_NEAR(find(e, "D").estimate, -0.2, 0.05);
  EXPECT_EQ(find(e, "AB").status, "aliased with CD");
  check_golden("effects.md", markdown_effects(e));
  check_golden("effects.tex", latex_effects(e));
  check_golden("effects.csv", effects_csv(all));
}

// A fraction of the study's own cells (report: effects: fractions:): the cells fraction_of keeps
// are the cells the fractional_factorial design with the same generator runs (golden_study(true)
// builds them as study/design.cpp does), its analysis aliases what that design aliases, and the
// side-by-side emitters match their goldens.
TEST(Effects, AFractionOfTheStudysOwnCellsBesideTheWhole) {
  const StudyResults full = golden_study(false), half = golden_study(true);
  const StudyResults part = fraction_of(full, FractionSpec{"half fraction D = ABC", {{"D", "ABC"}}});
  std::set<std::string> got, want;
  for (const TrialResult& t : part.trials) got.insert(t.cell);
  for (const TrialResult& t : half.trials) want.insert(t.cell);
  EXPECT_EQ(got, want);
  EXPECT_EQ(part.trials.size(), 8u * 3u);

  ReportSpec spec = parse_report_spec(full.metrics, nlohmann::json::parse(R"J({"effects": {"order": 2,
      "fractions": [{"name": "half fraction (D = ABC)", "generators": {"D": "ABC"}}]}})J"));
  ASSERT_EQ(spec.effects->fractions.size(), 1u);
  EXPECT_EQ(spec.effects->fractions[0].generators, (std::vector<std::pair<std::string, std::string>>{{"D", "ABC"}}));
  const auto whole = analyse_study_effects(full, *spec.effects);
  const auto frac = analyse_study_effects(part, *spec.effects);
  EXPECT_TRUE(find(whole[0], "AB").estimable);
  EXPECT_EQ(find(frac[0], "AB").status, "aliased with CD");
  EXPECT_NEAR(find(frac[0], "A").estimate, find(whole[0], "A").estimate, 0.02);
  const std::string md = markdown_effects_beside(whole[0], frac[0], "half fraction (D = ABC)");
  EXPECT_NE(md.find("| agent.lr x torso.width | "), std::string::npos) << md;
  EXPECT_NE(md.find("| aliased with CD | "), std::string::npos) << md;
  check_golden("effects_beside.md", md);
  check_golden("effects_beside.csv", effects_beside_csv(whole, frac, "half fraction (D = ABC)", true));

  // Letters that name no factor, and a manifest's malformed fractions.
  EXPECT_THROW(fraction_of(full, FractionSpec{"bad", {{"E", "ABC"}}}), std::invalid_argument);
  auto bad = [&](const char* j) {
    try {
      parse_report_spec(full.metrics, nlohmann::json::parse(j));
    } catch (const BadSpec& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(bad(R"({"effects": {"fractions": [{"generators": {"D": "ABC"}}]}})").find("needs a name"), std::string::npos);
  EXPECT_NE(bad(R"({"effects": {"fractions": [{"name": "x", "generators": {"D": "A"}}]}})").find("at least two"), std::string::npos);
  EXPECT_NE(bad(R"({"effects": {"fractions": [{"name": "x", "generators": {"DE": "ABC"}}]}})").find("one letter"), std::string::npos);
}

TEST(Effects, LatexCompilesInAMinimalDocument) {
  ASSERT_EQ(std::system("pdflatex --version >/dev/null 2>&1"), 0) << "pdflatex not installed: scripts/install-deps";
  const fs::path tmp = fs::temp_directory_path() / ("erts_effects_latex_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  const StudyResults r = golden_study();
  const auto all = analyse_study_effects(r, *parse_report_spec(r.metrics, r.report).effects);
  std::ofstream(tmp / "effects.tex") << latex_effects(all[0]);
  std::ofstream(tmp / "doc.tex") << "\\documentclass{article}\n\\usepackage{booktabs}\n\\begin{document}\n"
                                    "\\input{effects.tex}\n\\end{document}\n";
  const std::string cmd = "cd " + tmp.string() + " && pdflatex -interaction=nonstopmode -halt-on-error doc.tex >/dev/null";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_TRUE(fs::exists(tmp / "doc.pdf"));
  fs::remove_all(tmp);
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

TEST(Effects, ReportWritesTablesAndPlotsByteIdentically) {
  const StudyResults r = golden_study(false);
  const fs::path dir = fs::temp_directory_path() / ("erts-effects-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  write_report(r, (dir / "a").string());
  write_report(r, (dir / "b").string());
  for (const char* f : {"report.md", "tables/effects.csv", "tables/effects_final_tau.tex",
                        "plots/effects_final_tau_pareto.dat", "plots/effects_final_tau_pareto.gp",
                        "plots/effects_final_tau_halfnormal.dat", "plots/effects_final_tau_interaction_AB.dat"}) {
    ASSERT_TRUE(fs::exists(dir / "a" / f)) << f;
    EXPECT_EQ(slurp(dir / "a" / f), slurp(dir / "b" / f)) << f;
  }
  const std::string md = slurp(dir / "a" / "report.md");
  EXPECT_NE(md.find("## Effects"), std::string::npos);
  EXPECT_NE(md.find("### Effects on final(tau)"), std::string::npos);
  if (gnuplot_available()) {
    // Drawn, and every label fits the canvas: the bars and points are labelled by factor name
    // ("agent.train_freq x agent.huber_delta", the longest here), not by letter.
    for (const char* png : {"plots/effects_final_tau_pareto.png", "plots/effects_final_tau_halfnormal.png",
                            "plots/effects_final_tau_interaction_AB.png"}) {
      ASSERT_TRUE(fs::exists(dir / "a" / png)) << png;
      EXPECT_EQ(testing::ink_on_edges(dir / "a" / png), "") << png;
    }
  }
  check_golden("effects_pareto.dat", slurp(dir / "a" / "plots/effects_final_tau_pareto.dat"));
  check_golden("effects_interaction_AB.dat", slurp(dir / "a" / "plots/effects_final_tau_interaction_AB.dat"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace erts::reports
