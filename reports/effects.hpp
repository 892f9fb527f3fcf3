// Factorial effects analysis (manifest `report: effects:`): a linear model over the finished
// trials of a factorial study, solved by SuiteSparseQR, and what it can and cannot estimate.
//
//   report:
//     effects:
//       metrics: [final(tau), mean(eval_return)]   # default: the manifest's `metrics:`
//       order: 2              # 1 main effects, 2 (default) + two-way, 3 + three-way interactions
//       ci: auto              # auto | t | bootstrap (auto: bootstrap with >= 20 seeds, else t)
//       resamples: 1000       # bootstrap resamples (fixed seed: reports are byte-identical)
//       interaction_plots: 3  # interaction plots of the strongest estimable two-way interactions
//       fractions:            # regular fractions of the study's own cells, analysed beside it
//         - {name: "half fraction", generators: {F: ABCDE}}   # (FractionSpec below)
//
// Model. y = intercept + sum over terms (main effects and interactions up to `order`) + seed
// block + error, with indicator (one-hot) coding: one column per level of a factor, one per
// level combination of an interaction, one per seed. Seeds are blocks: a seed gives every cell
// the same initial network and env starts. The matrix is rank-deficient by construction (each
// factor's columns add up to the intercept); SuiteSparseQR (Eigen's SPQRSupport) factors it
// as X P = Q R with numerical rank r (SPQR's default tolerance, 20 (m + n) eps max |column|).
//
// Effects are contrasts, differences between level means: a main effect is the mean response
// at a level minus the mean at the factor's base level (the first level: the low level of a
// two-level factor, the manifest's first listed level, the base cell of a leave-one-out),
// averaged over the levels of every other factor (least-squares marginal means, which equal
// the plain level means in a balanced design). A two-way interaction of levels (a, b) is
// half the difference of differences, (m_ab - m_a0 - m_0b + m_00) / 2; with two levels each,
// that is the difference between the mean at x_A x_B = +1 and at -1 (Box, Hunter & Hunter's
// effect). A three-way interaction is (1/4) sum of +-m over the 8 corners. A contrast c'b is
// estimable iff c lies in the row space of X (checked on R: the pivoted c = [c1; c2] must
// satisfy R12' u = c2 with R11' u = c1); then its estimate is c'b for the basic solution and
// its standard error sigma |u| (sigma^2 = RSS / (n - r)). A contrast that is not estimable is
// never printed as a number: "aliased with X" (a two-level effect whose +-1 column over the
// cells that ran equals +- that of X, another effect of the model) or "not estimable from
// this design".
//
// One-factor-at-a-time designs (leave_one_out: every cell differs from one base cell in one
// factor) fit main effects only, each against the base with every other factor at its base
// level; interactions are reported as not estimable from the design.
//
// 95% CI: "t" is t(n - r) * se from the block model; "bootstrap" resamples the seeds with
// replacement jointly across all cells (a drawn seed brings its trial in every cell; repeated
// seeds are separate blocks), refits and takes the 2.5 / 97.5 percentiles (seed
// kEffectsBootstrapSeed). auto uses the bootstrap from 20 seeds on: with 10 seeds a percentile
// bootstrap covers well below 95%, with 3 seeds there are only 10 distinct resamples.
//
// Share of variance: Type II sums of squares (each term adjusted for the seeds and every term
// that does not contain it: SS = RSS(without the term and its superterms) - RSS(without its
// superterms)), divided by the corrected total sum of squares. In a balanced (orthogonal)
// design Types I, II and III coincide and the shares with the seeds' and the residual's add
// up to 1; with missing cells they need not.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/results.hpp"
#include "reports/metrics.hpp"

namespace erts::reports {

inline constexpr std::uint64_t kEffectsBootstrapSeed = 0x65727473'45464601ULL;  // "ertsEFF" + 1
inline constexpr int kBootstrapMinSeeds = 20;

// A regular two-level fraction of the study's own cells, analysed beside the whole study
// (`fractions:` in `report: effects:`): the cells whose +-1 levels satisfy G = W for every
// generator (letters as the effects table's legend: A = the first factor the cell labels list;
// -1 is a factor's level in the study's first cell, the manifest's first listed level), the
// principal fraction as a fractional_factorial design with the same generators runs. Since a
// trial is a function of its configuration and seed, its trials are the ones that design
// would run, so the analysis is what that study's report would show (what the fraction
// estimates, against the full design's).
struct FractionSpec {
  std::string name;                                      // its column heading
  std::vector<std::pair<std::string, std::string>> generators;  // {"F", "ABCDE"}
};

struct EffectsSpec {
  std::vector<Metric> metrics;
  std::vector<FractionSpec> fractions;
  int order = 2;
  enum class Ci { automatic, t, bootstrap };
  Ci ci = Ci::automatic;
  int resamples = 1000;
  int interaction_plots = 3;
};

// The analysis input: per factor its levels (level 0 is the base), and per observation its
// level index for each factor, its seed block and its value.
struct EffectsProblem {
  std::vector<std::string> factors;                    // names, in order (letters A, B, ...)
  std::vector<std::vector<std::string>> levels;        // [factor][level]
  std::vector<std::string> seeds;                      // block names
  struct Obs {
    std::vector<int> level;  // per factor
    int seed = 0;            // index into seeds
    double y = 0;
  };
  std::vector<Obs> obs;
};

enum class Solver { spqr, dense_colpiv };  // dense: Eigen ColPivHouseholderQR (tests)

struct Effect {
  std::string name;            // "agent.lr" or "agent.lr x torso.width"
  std::string word;            // letters: "A", "AB"
  std::vector<int> factors;    // factor indices
  std::vector<int> levels;     // the non-base level of each
  std::string contrast;        // "1e-3 - 3e-4" (the levels compared)
  bool estimable = false;
  double estimate = 0, se = 0, ci_lo = 0, ci_hi = 0;
  bool share_shown = false;    // the first contrast of its term carries the term's share
  double ss = 0, share = 0;    // Type II SS of the whole term, and SS / SS_total
  std::vector<std::string> aliases;  // two-level: the words with the same +-1 column (every
                                     // length up to kAllAliasFactors factors, else <= 3)
  std::string status;          // "" (estimated), "aliased with ...", "not estimable from this design"
};

// Up to this many factors an effect's alias list names interactions of every order (2^k - 1
// words); beyond it, of up to three factors.
constexpr int kAllAliasFactors = 10;

struct EffectsResult {
  std::string metric;
  int alias_max_len = 3;       // the longest word the alias lists consider
  int order = 2;               // the model's order (1 for a one-factor-at-a-time design)
  bool one_factor_at_a_time = false;
  std::vector<std::string> factors, letters_legend;
  int n = 0, columns = 0, rank = 0, df = 0, seeds = 0, cells_run = 0, cells_full = 0;
  double sigma = 0;
  std::string ci_method;       // "t(df = 45) from the block model" | "seed bootstrap (1000 ...)"
  double ss_total = 0, ss_seeds = 0, ss_resid = 0;
  std::vector<Effect> effects;
  std::vector<std::string> short_cells;  // "cell: 3/5 seeds finished (missing seeds 2, 4)"
  std::vector<std::string> notes;
};

// Throws std::invalid_argument when the problem has no factors or no observations.
EffectsResult analyse_effects(const EffectsProblem& p, int order, EffectsSpec::Ci ci = EffectsSpec::Ci::t,
                              int resamples = 1000, Solver solver = Solver::spqr);

// The problem of one metric over a study's finished trials (failed trials, undefined and
// never-reached values are left out and listed in `notes`): factors in the order the cell
// labels list them, levels numeric-ascending when all are numbers, else in design order.
EffectsProblem effects_problem(const StudyResults& r, const Metric& m, std::vector<std::string>* notes,
                               std::vector<std::string>* short_cells);

// Every metric of the spec over the study.
std::vector<EffectsResult> analyse_study_effects(const StudyResults& r, const EffectsSpec& spec);

// The trials of `r` in fraction `f` (FractionSpec): the study with only those trials. Throws
// std::invalid_argument when a letter names no factor, or a factor of a word has not two levels.
StudyResults fraction_of(const StudyResults& r, const FractionSpec& f);

// Two analyses of one metric side by side (the same model terms): the whole study's effect,
// estimate and CI, beside the fraction's estimate and CI or why it has none ("aliased with
// ..."). Markdown, and CSV rows (metric, effect, contrast, then each side's status, estimate,
// ci_lo, ci_hi).
std::string markdown_effects_beside(const EffectsResult& whole, const EffectsResult& part, const std::string& name);
std::string effects_beside_csv(const std::vector<EffectsResult>& whole, const std::vector<EffectsResult>& part,
                               const std::string& name, bool header);

// Emitters: Markdown section, LaTeX booktabs table, CSV (one row per effect).
std::string markdown_effects(const EffectsResult& e);
std::string latex_effects(const EffectsResult& e);
std::string effects_csv(const std::vector<EffectsResult>& all);

// Observed mean at each level pair of a two-way interaction, for its plot.
struct InteractionMeans {
  std::string a, b;                          // factor names
  std::vector<std::string> a_levels, b_levels;
  std::vector<std::vector<double>> mean;     // [b level][a level]; NaN without data
};
InteractionMeans interaction_means(const EffectsProblem& p, int fa, int fb);

// Student t quantile and the standard normal quantile (for the half-normal plot).
double t_quantile(double p, double df);
double normal_quantile(double p);

}  // namespace erts::reports
