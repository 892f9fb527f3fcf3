#include "reports/effects.hpp"

#include <Eigen/Dense>
#include <Eigen/SPQRSupport>
#include <Eigen/Sparse>
#include <algorithm>
#include <functional>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "core/params.hpp"
#include "reports/format.hpp"
#include "reports/stats.hpp"
#include "reports/table.hpp"

namespace erts::reports {
namespace {

using SpMat = Eigen::SparseMatrix<double, Eigen::ColMajor, SuiteSparse_long>;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---------------------------------------------------------------------------------------------
// Special functions: regularized incomplete beta (Numerical Recipes' continued fraction).

double betacf(double a, double b, double x) {
  const int max_it = 300;
  const double eps = 1e-15, fpmin = 1e-300;
  double qab = a + b, qap = a + 1, qam = a - 1, c = 1, d = 1 - qab * x / qap;
  if (std::fabs(d) < fpmin) d = fpmin;
  d = 1 / d;
  double h = d;
  for (int m = 1; m <= max_it; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1 + aa * d;
    if (std::fabs(d) < fpmin) d = fpmin;
    c = 1 + aa / c;
    if (std::fabs(c) < fpmin) c = fpmin;
    d = 1 / d;
    h *= d * c;
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1 + aa * d;
    if (std::fabs(d) < fpmin) d = fpmin;
    c = 1 + aa / c;
    if (std::fabs(c) < fpmin) c = fpmin;
    d = 1 / d;
    const double del = d * c;
    h *= del;
    if (std::fabs(del - 1) < eps) break;
  }
  return h;
}

double ibeta(double a, double b, double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  const double bt = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) +
                             b * std::log(1 - x));
  if (x < (a + 1) / (a + b + 2)) return bt * betacf(a, b, x) / a;
  return 1 - bt * betacf(b, a, 1 - x) / b;
}

double t_cdf(double t, double df) {
  const double x = df / (df + t * t);
  const double tail = 0.5 * ibeta(df / 2, 0.5, x);
  return t >= 0 ? 1 - tail : tail;
}

// ---------------------------------------------------------------------------------------------
// The model: terms (factor subsets), their indicator columns, the seed columns.

struct Term {
  std::vector<int> factors;
  int col0 = 0, ncols = 0;
};

struct Model {
  std::vector<Term> terms;  // terms[0] is the intercept (no factors)
  int seed_col0 = 0, ncols = 0;
};

int term_col(const Term& t, const std::vector<std::vector<std::string>>& levels, const std::vector<int>& lv) {
  int idx = 0;
  for (int f : t.factors) idx = idx * static_cast<int>(levels[static_cast<std::size_t>(f)].size()) + lv[static_cast<std::size_t>(f)];
  return t.col0 + idx;
}

Model make_model(const EffectsProblem& p, int order) {
  Model m;
  const int k = static_cast<int>(p.factors.size());
  m.terms.push_back({{}, 0, 1});
  int col = 1;
  auto add = [&](std::vector<int> fs) {
    Term t{fs, col, 1};
    for (int f : fs) t.ncols *= static_cast<int>(p.levels[static_cast<std::size_t>(f)].size());
    col += t.ncols;
    m.terms.push_back(t);
  };
  for (int i = 0; i < k; ++i) add({i});
  if (order >= 2)
    for (int i = 0; i < k; ++i)
      for (int j = i + 1; j < k; ++j) add({i, j});
  if (order >= 3)
    for (int i = 0; i < k; ++i)
      for (int j = i + 1; j < k; ++j)
        for (int l = j + 1; l < k; ++l) add({i, j, l});
  m.seed_col0 = col;
  m.ncols = col + static_cast<int>(p.seeds.size());
  return m;
}

// obs_seed[i]: the block of observation i (a bootstrap renumbers them); nblocks blocks.
SpMat design_matrix(const EffectsProblem& p, const Model& m, const std::vector<int>& rows,
                    const std::vector<int>& block, int nblocks) {
  std::vector<Eigen::Triplet<double, SuiteSparse_long>> trip;
  trip.reserve(rows.size() * (m.terms.size() + 1));
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const auto& o = p.obs[static_cast<std::size_t>(rows[r])];
    for (const Term& t : m.terms)
      trip.emplace_back(static_cast<SuiteSparse_long>(r), term_col(t, p.levels, o.level), 1.0);
    trip.emplace_back(static_cast<SuiteSparse_long>(r), m.seed_col0 + block[r], 1.0);
  }
  SpMat X(static_cast<Eigen::Index>(rows.size()), m.seed_col0 + nblocks);
  X.setFromTriplets(trip.begin(), trip.end());
  return X;
}

// ---------------------------------------------------------------------------------------------
// A least-squares fit: X P = Q R, numerical rank r, basic solution (non-pivot columns zero).

struct Fit {
  int rank = 0, cols = 0;
  std::vector<int> piv;        // pivoted column j is original column piv[j]
  Eigen::MatrixXd R;           // the first r rows of R (r x cols, pivoted order)
  Eigen::VectorXd z;           // (Q' y).head(r)
  Eigen::VectorXd beta;        // basic solution, original column order
  double rss = 0;
};

Fit fit_ls(const SpMat& X, const Eigen::VectorXd& y, Solver solver) {
  Fit f;
  f.cols = static_cast<int>(X.cols());
  Eigen::VectorXd qty;
  if (solver == Solver::spqr) {
    Eigen::SPQR<SpMat> qr;
    qr.compute(X);
    if (qr.info() != Eigen::Success) throw std::runtime_error("SuiteSparseQR failed to factor the effects model");
    f.rank = static_cast<int>(qr.rank());
    const Eigen::Index r = f.rank;
    SpMat R = qr.matrixR();
    f.R = Eigen::MatrixXd(R.topRows(r));
    const auto perm = qr.colsPermutation();
    f.piv.assign(perm.indices().data(), perm.indices().data() + perm.indices().size());
    qty = qr.matrixQ().transpose() * y;
  } else {
    const Eigen::MatrixXd D(X);
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(D.rows(), D.cols());
    qr.setThreshold(20.0 * static_cast<double>(D.rows() + D.cols()) * std::numeric_limits<double>::epsilon());
    qr.compute(D);
    f.rank = static_cast<int>(qr.rank());
    f.R = qr.matrixR().topRows(f.rank).triangularView<Eigen::Upper>();
    const auto& ind = qr.colsPermutation().indices();
    f.piv.assign(ind.data(), ind.data() + ind.size());
    qty = qr.householderQ().transpose() * y;
  }
  const int r = f.rank;
  f.z = qty.head(r);
  Eigen::VectorXd x1 = f.R.topLeftCorner(r, r).triangularView<Eigen::Upper>().solve(f.z);
  f.beta = Eigen::VectorXd::Zero(f.cols);
  for (int j = 0; j < r; ++j) f.beta[f.piv[static_cast<std::size_t>(j)]] = x1[j];
  f.rss = (y - X * f.beta).squaredNorm();
  return f;
}

struct Estimate {
  bool estimable = false;
  double value = 0, se_unit = 0;  // se = sigma * se_unit
};

Estimate contrast(const Fit& f, const Eigen::VectorXd& c) {
  Estimate e;
  const int r = f.rank, n = f.cols;
  Eigen::VectorXd cp(n);
  for (int j = 0; j < n; ++j) cp[j] = c[f.piv[static_cast<std::size_t>(j)]];
  const Eigen::VectorXd u =
      f.R.topLeftCorner(r, r).transpose().triangularView<Eigen::Lower>().solve(cp.head(r));
  const double resid = n > r ? (f.R.rightCols(n - r).transpose() * u - cp.tail(n - r)).lpNorm<Eigen::Infinity>() : 0.0;
  const double scale = std::max(1.0, c.lpNorm<Eigen::Infinity>());
  e.estimable = resid <= 1e-7 * scale * std::max(1.0, u.lpNorm<Eigen::Infinity>());
  e.value = c.dot(f.beta);
  e.se_unit = u.norm();
  return e;
}

// RSS of the model restricted to `keep` columns, from the full fit: the residual outside the
// full column space plus the reduced fit of z on the kept columns of R P'. That reduced
// problem is small (rank x kept) and dense (R has filled in), so it is a dense column-pivoted
// QR, not another sparse factorisation.
double rss_subset(const Fit& f, const std::vector<int>& keep) {
  const int r = f.rank;
  std::vector<int> where(static_cast<std::size_t>(f.cols), -1);  // original col -> pivoted
  for (int j = 0; j < f.cols; ++j) where[static_cast<std::size_t>(f.piv[static_cast<std::size_t>(j)])] = j;
  Eigen::MatrixXd S(r, static_cast<Eigen::Index>(keep.size()));
  for (std::size_t k = 0; k < keep.size(); ++k) S.col(static_cast<Eigen::Index>(k)) = f.R.col(where[static_cast<std::size_t>(keep[k])]);
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(S.rows(), S.cols());
  qr.setThreshold(20.0 * static_cast<double>(S.rows() + S.cols()) * std::numeric_limits<double>::epsilon());
  qr.compute(S);
  // The residual of z is the part of Q'z below the numerical rank (solve() would use every
  // pivot above Eigen's own eps-level cut, not this threshold).
  const Eigen::VectorXd qz = qr.householderQ().transpose() * f.z;
  return f.rss + qz.tail(qz.size() - qr.rank()).squaredNorm();
}

// The contrast vector of effect (factors fs at non-base levels ls) over the model's columns.
Eigen::VectorXd contrast_vector(const EffectsProblem& p, const Model& m, const std::vector<int>& fs,
                                const std::vector<int>& ls) {
  Eigen::VectorXd c = Eigen::VectorXd::Zero(m.ncols);
  const int mm = static_cast<int>(fs.size());
  const double scale = 1.0 / std::ldexp(1.0, mm - 1);
  for (int s = 0; s < (1 << mm); ++s) {
    std::map<int, int> fixed_level;  // factor -> level at this corner
    int ones = 0;
    for (int i = 0; i < mm; ++i) {
      const bool hi = (s >> i) & 1;
      ones += hi;
      fixed_level[fs[static_cast<std::size_t>(i)]] = hi ? ls[static_cast<std::size_t>(i)] : 0;
    }
    const double sign = ((mm - ones) % 2 == 0 ? 1.0 : -1.0) * scale;
    for (const Term& t : m.terms) {
      // Enumerate the term's level combinations (mixed radix, first factor slowest).
      std::vector<int> lv(t.factors.size(), 0);
      for (int idx = 0; idx < t.ncols; ++idx) {
        int rem = idx;
        for (int q = static_cast<int>(t.factors.size()) - 1; q >= 0; --q) {
          const int L = static_cast<int>(p.levels[static_cast<std::size_t>(t.factors[static_cast<std::size_t>(q)])].size());
          lv[static_cast<std::size_t>(q)] = rem % L;
          rem /= L;
        }
        double w = 1;
        for (std::size_t q = 0; q < t.factors.size(); ++q) {
          const int f = t.factors[q];
          auto it = fixed_level.find(f);
          if (it != fixed_level.end()) w *= it->second == lv[q] ? 1.0 : 0.0;
          else w /= static_cast<double>(p.levels[static_cast<std::size_t>(f)].size());
        }
        c[t.col0 + idx] += sign * w;
      }
    }
  }
  return c;
}

std::string letters_of(const std::vector<int>& fs) {
  std::string s;
  for (int f : fs) s += static_cast<char>('A' + f);
  return s;
}

bool contains_all(const std::vector<int>& big, const std::vector<int>& small) {
  for (int f : small)
    if (std::find(big.begin(), big.end(), f) == big.end()) return false;
  return true;
}

}  // namespace

double t_quantile(double p, double df) {
  if (p <= 0 || p >= 1) return kNaN;
  double lo = -1e4, hi = 1e4;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (t_cdf(mid, df) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double normal_quantile(double p) {
  if (p <= 0 || p >= 1) return kNaN;
  double lo = -40, hi = 40;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

EffectsResult analyse_effects(const EffectsProblem& p, int order, EffectsSpec::Ci ci, int resamples,
                              Solver solver) {
  if (p.factors.empty()) throw std::invalid_argument("effects: the design has no factors");
  if (p.obs.empty()) throw std::invalid_argument("effects: no finished trial with a defined value");
  const int k = static_cast<int>(p.factors.size());
  if (k > 26) throw std::invalid_argument("effects: at most 26 factors");
  EffectsResult out;
  out.factors = p.factors;
  for (int i = 0; i < k; ++i)
    out.letters_legend.push_back(std::string(1, static_cast<char>('A' + i)) + " = " + p.factors[static_cast<std::size_t>(i)]);
  out.n = static_cast<int>(p.obs.size());
  out.seeds = static_cast<int>(p.seeds.size());

  // Distinct cells that ran, and the full grid's size.
  std::set<std::vector<int>> cells;
  for (const auto& o : p.obs) cells.insert(o.level);
  out.cells_run = static_cast<int>(cells.size());
  out.cells_full = 1;
  for (const auto& l : p.levels) out.cells_full *= static_cast<int>(l.size());
  bool two_level = true;
  for (const auto& l : p.levels) two_level = two_level && l.size() == 2;

  // One factor at a time: every other cell differs from one base cell in exactly one factor.
  if (k >= 2 && out.cells_run < out.cells_full) {
    for (const auto& b : cells) {
      bool ofat = true;
      for (const auto& c : cells) {
        int diff = 0;
        for (int i = 0; i < k; ++i) diff += c[static_cast<std::size_t>(i)] != b[static_cast<std::size_t>(i)];
        ofat = ofat && diff <= 1;
      }
      if (ofat) {
        out.one_factor_at_a_time = true;
        bool at_base = true;
        for (int i = 0; i < k; ++i) at_base = at_base && b[static_cast<std::size_t>(i)] == 0;
        if (!at_base) out.notes.push_back("the base cell is not at every factor's first level; effects are against level 0 of each factor");
        break;
      }
    }
  }
  out.order = out.one_factor_at_a_time ? 1 : std::min(order, k);
  if (out.one_factor_at_a_time)
    out.notes.push_back("one factor at a time (leave-one-out): each main effect is measured against the base "
                        "cell with every other factor at its base level; interactions are not estimable from this design");

  const Model model = make_model(p, out.order);
  std::vector<int> rows(p.obs.size()), block(p.obs.size());
  for (std::size_t i = 0; i < p.obs.size(); ++i) {
    rows[i] = static_cast<int>(i);
    block[i] = p.obs[i].seed;
  }
  Eigen::VectorXd y(out.n);
  for (int i = 0; i < out.n; ++i) y[i] = p.obs[static_cast<std::size_t>(i)].y;
  const SpMat X = design_matrix(p, model, rows, block, out.seeds);
  const Fit fit = fit_ls(X, y, solver);
  out.columns = fit.cols;
  out.rank = fit.rank;
  out.df = out.n - out.rank;
  out.ss_resid = fit.rss;
  out.sigma = out.df > 0 ? std::sqrt(fit.rss / out.df) : kNaN;
  const double ybar = y.mean();
  out.ss_total = (y.array() - ybar).square().sum();

  // +-1 columns over the cells that ran, for the algebraic aliases of two-level designs, up to
  // sign (first entry +1): words with equal columns here are aliases.
  std::vector<std::vector<int>> cell_list(cells.begin(), cells.end());
  auto sign_col = [&](const std::vector<int>& fs) {
    std::vector<int> s;
    for (const auto& c : cell_list) {
      int v = 1;
      for (int f : fs) v *= c[static_cast<std::size_t>(f)] == 1 ? 1 : -1;
      s.push_back(v);
    }
    if (!s.empty() && s[0] < 0)
      for (int& v : s) v = -v;
    return s;
  };
  // The words the alias lists are made of: every interaction when there are at most
  // kAllAliasFactors factors (2^k - 1 words: a half fraction's A = BCDEF is named), else those
  // of up to three factors; by length, then letters.
  out.alias_max_len = k <= kAllAliasFactors ? k : 3;
  std::vector<std::vector<int>> words;
  std::map<std::vector<int>, std::vector<std::vector<int>>> by_column;  // |column| -> words
  if (two_level && !out.one_factor_at_a_time) {
    std::vector<int> w;
    const std::function<void(int)> grow = [&](int from) {
      for (int i = from; i < k; ++i) {
        w.push_back(i);
        words.push_back(w);
        if (static_cast<int>(w.size()) < out.alias_max_len) grow(i + 1);
        w.pop_back();
      }
    };
    grow(0);
    std::stable_sort(words.begin(), words.end(),
                     [](const auto& a, const auto& b) { return a.size() < b.size(); });
    for (const auto& word : words) by_column[sign_col(word)].push_back(word);
  }

  // Effects: every contrast of every term (the intercept excluded), in model order, and the
  // interactions the model leaves out when it is one factor at a time.
  std::vector<std::vector<int>> effect_terms;
  for (std::size_t t = 1; t < model.terms.size(); ++t) effect_terms.push_back(model.terms[t].factors);
  if (out.one_factor_at_a_time && order >= 2)
    for (int i = 0; i < k; ++i)
      for (int j = i + 1; j < k; ++j) effect_terms.push_back({i, j});

  const double tq = out.df > 0 ? t_quantile(0.975, out.df) : kNaN;
  std::vector<Eigen::VectorXd> cvecs;
  for (const auto& fs : effect_terms) {
    const bool in_model = static_cast<int>(fs.size()) <= out.order;
    // Non-base level combinations, first factor slowest.
    std::vector<std::vector<int>> combos(1);
    for (int f : fs) {
      std::vector<std::vector<int>> next;
      for (const auto& c : combos)
        for (int l = 1; l < static_cast<int>(p.levels[static_cast<std::size_t>(f)].size()); ++l) {
          auto d = c;
          d.push_back(l);
          next.push_back(d);
        }
      combos = next;
    }
    bool first = true;
    for (const auto& ls : combos) {
      Effect e;
      e.factors = fs;
      e.levels = ls;
      e.word = letters_of(fs);
      for (std::size_t q = 0; q < fs.size(); ++q) {
        const auto& lv = p.levels[static_cast<std::size_t>(fs[q])];
        e.name += (q ? " x " : "") + p.factors[static_cast<std::size_t>(fs[q])];
        const std::string diff = lv[static_cast<std::size_t>(ls[q])] + " - " + lv[0];
        e.contrast += (q ? " x " : "") + (fs.size() > 1 ? "(" + diff + ")" : diff);
      }
      e.share_shown = first;
      first = false;
      if (two_level && !by_column.empty()) {
        for (const auto& w : by_column[sign_col(fs)])
          if (w != fs) e.aliases.push_back(letters_of(w));
      }
      if (!in_model) {
        e.status = "not estimable from this design (one factor at a time)";
        cvecs.emplace_back();
        out.effects.push_back(e);
        continue;
      }
      Eigen::VectorXd c = contrast_vector(p, model, fs, ls);
      const Estimate est = contrast(fit, c);
      e.estimable = est.estimable && out.df >= 0;
      if (e.estimable) {
        e.estimate = est.value;
        e.se = out.sigma * est.se_unit;
        e.ci_lo = e.estimate - tq * e.se;
        e.ci_hi = e.estimate + tq * e.se;
      } else {
        std::string with;
        if (two_level && !by_column.empty()) {
          for (const auto& w : by_column[sign_col(fs)])
            if (w != fs && static_cast<int>(w.size()) <= out.order)
              with += (with.empty() ? "" : ", ") + letters_of(w);
        }
        e.status = with.empty() ? "not estimable from this design" : "aliased with " + with;
        // The aliases column keeps what the status does not name: higher-order words.
        e.aliases.erase(std::remove_if(e.aliases.begin(), e.aliases.end(),
                                       [&](const std::string& w) { return static_cast<int>(w.size()) <= out.order; }),
                        e.aliases.end());
      }
      cvecs.push_back(c);
      out.effects.push_back(e);
    }
  }

  // Type II sums of squares per term, and the seeds'.
  std::vector<int> all_cols(static_cast<std::size_t>(fit.cols));
  for (int j = 0; j < fit.cols; ++j) all_cols[static_cast<std::size_t>(j)] = j;
  auto cols_without = [&](const std::vector<int>& drop_term, bool drop_itself) {
    std::vector<int> keep;
    for (int j = 0; j < model.terms[0].ncols; ++j) keep.push_back(j);
    for (std::size_t t = 1; t < model.terms.size(); ++t) {
      const Term& term = model.terms[t];
      const bool super = term.factors.size() > drop_term.size() && contains_all(term.factors, drop_term);
      const bool self = term.factors == drop_term;
      if (super || (self && drop_itself)) continue;
      for (int j = 0; j < term.ncols; ++j) keep.push_back(term.col0 + j);
    }
    for (int j = model.seed_col0; j < fit.cols; ++j) keep.push_back(j);
    return keep;
  };
  std::map<std::vector<int>, double> term_ss;
  for (std::size_t t = 1; t < model.terms.size(); ++t) {
    const auto& fs = model.terms[t].factors;
    const bool any_estimable = std::any_of(out.effects.begin(), out.effects.end(), [&](const Effect& e) {
      return e.factors == fs && e.estimable;
    });
    if (!any_estimable) continue;
    const bool has_super = std::any_of(model.terms.begin(), model.terms.end(), [&](const Term& u) {
      return u.factors.size() > fs.size() && contains_all(u.factors, fs);
    });
    const double with = has_super ? rss_subset(fit, cols_without(fs, false)) : fit.rss;
    const double without = rss_subset(fit, cols_without(fs, true));
    term_ss[fs] = std::max(0.0, without - with);
  }
  {
    std::vector<int> keep;
    for (int j = 0; j < model.seed_col0; ++j) keep.push_back(j);
    out.ss_seeds = std::max(0.0, rss_subset(fit, keep) - fit.rss);
  }
  for (Effect& e : out.effects)
    if (e.estimable && term_ss.count(e.factors)) {
      e.ss = term_ss[e.factors];
      e.share = out.ss_total > 0 ? e.ss / out.ss_total : kNaN;
    }

  // Confidence intervals.
  const bool boot = ci == EffectsSpec::Ci::bootstrap ||
                    (ci == EffectsSpec::Ci::automatic && out.seeds >= kBootstrapMinSeeds);
  if (!boot) {
    out.ci_method = "t-intervals from the block model: estimate +- t(0.975, df = " + std::to_string(out.df) +
                    ") x standard error, sigma from the residual";
    if (ci == EffectsSpec::Ci::automatic)
      out.ci_method += " (" + std::to_string(out.seeds) + " seeds: fewer than " +
                       std::to_string(kBootstrapMinSeeds) + " for a seed bootstrap)";
  } else {
    out.ci_method = "seed bootstrap: " + std::to_string(resamples) +
                    " resamples of the seeds with replacement, jointly across all cells, percentile "
                    "interval (fixed resampling seed)";
    std::vector<std::vector<int>> rows_of_seed(static_cast<std::size_t>(out.seeds));
    for (std::size_t i = 0; i < p.obs.size(); ++i) rows_of_seed[static_cast<std::size_t>(p.obs[i].seed)].push_back(static_cast<int>(i));
    std::vector<std::vector<double>> draws(out.effects.size());
    SplitMix64 rng(kEffectsBootstrapSeed);
    for (int b = 0; b < resamples; ++b) {
      std::vector<int> brow, bblock;
      for (int s = 0; s < out.seeds; ++s) {
        const auto pick = static_cast<std::size_t>(rng.below(static_cast<std::uint64_t>(out.seeds)));
        for (int r : rows_of_seed[pick]) {
          brow.push_back(r);
          bblock.push_back(s);
        }
      }
      Eigen::VectorXd by(static_cast<Eigen::Index>(brow.size()));
      for (std::size_t i = 0; i < brow.size(); ++i) by[static_cast<Eigen::Index>(i)] = p.obs[static_cast<std::size_t>(brow[i])].y;
      const Fit bf = fit_ls(design_matrix(p, model, brow, bblock, out.seeds), by, solver);
      for (std::size_t e = 0; e < out.effects.size(); ++e) {
        if (!out.effects[e].estimable) continue;
        const Estimate est = contrast(bf, cvecs[e]);
        if (est.estimable) draws[e].push_back(est.value);
      }
    }
    for (std::size_t e = 0; e < out.effects.size(); ++e) {
      if (!out.effects[e].estimable) continue;
      if (draws[e].size() < static_cast<std::size_t>(resamples) / 2) {
        out.effects[e].ci_lo = out.effects[e].ci_hi = kNaN;
        continue;
      }
      out.effects[e].ci_lo = percentile(draws[e], 2.5);
      out.effects[e].ci_hi = percentile(draws[e], 97.5);
    }
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// From a study's results.

namespace {

// The factors (ordered as the first trial's label lists them) and their levels (numeric-ascending
// when all are numbers, else in design order) of a study's trials: the problem without seeds and
// observations, shared by effects_problem and fraction_of.
EffectsProblem effects_factors(const StudyResults& r) {
  EffectsProblem p;
  const std::vector<const TrialResult*> trials = trials_in_design_order(r);
  // Factors: every factor name of the trials, ordered by where the first trial's label names
  // them ("a=1,b=2": the manifest's listed order), else alphabetically.
  std::set<std::string> names;
  for (const TrialResult* t : trials)
    for (const auto& [f, l] : t->factors) names.insert(f);
  std::vector<std::string> fs(names.begin(), names.end());
  if (!trials.empty()) {
    const std::string& label = trials.front()->cell;
    auto pos = [&](const std::string& f) {
      const auto at = label.find(f + "=");
      return at == std::string::npos ? std::string::npos : at;
    };
    std::stable_sort(fs.begin(), fs.end(), [&](const std::string& a, const std::string& b) { return pos(a) < pos(b); });
  }
  p.factors = fs;
  for (const std::string& f : fs) {
    std::vector<std::string> lv;
    for (const TrialResult* t : trials) {
      auto it = t->factors.find(f);
      if (it != t->factors.end() && std::find(lv.begin(), lv.end(), it->second) == lv.end()) lv.push_back(it->second);
    }
    const bool numeric = std::all_of(lv.begin(), lv.end(), [](const std::string& s) { return parse_double(s).has_value(); });
    if (numeric)
      std::stable_sort(lv.begin(), lv.end(), [](const std::string& a, const std::string& b) { return *parse_double(a) < *parse_double(b); });
    p.levels.push_back(lv);
  }
  return p;
}

}  // namespace

EffectsProblem effects_problem(const StudyResults& r, const Metric& m, std::vector<std::string>* notes,
                               std::vector<std::string>* short_cells) {
  EffectsProblem p = effects_factors(r);
  const std::vector<const TrialResult*> trials = trials_in_design_order(r);
  const std::vector<std::string>& fs = p.factors;
  std::vector<std::uint64_t> seeds;
  for (const TrialResult* t : trials)
    if (std::find(seeds.begin(), seeds.end(), t->seed) == seeds.end()) seeds.push_back(t->seed);
  std::sort(seeds.begin(), seeds.end());
  for (auto s : seeds) p.seeds.push_back(std::to_string(s));

  int failed = 0, undefined = 0, never = 0;
  std::map<std::string, std::vector<std::uint64_t>> used;  // cell -> seeds analysed
  for (const TrialResult* t : trials) {
    used[t->cell];
    if (t->status != "done") {
      ++failed;
      continue;
    }
    const double v = evaluate(m, t->log);
    if (std::isnan(v)) {
      ++undefined;
      continue;
    }
    if (std::isinf(v)) {
      ++never;
      continue;
    }
    EffectsProblem::Obs o;
    bool ok = true;
    for (const std::string& f : fs) {
      auto it = t->factors.find(f);
      if (it == t->factors.end()) {
        ok = false;
        break;
      }
      const auto& lv = p.levels[o.level.size()];
      o.level.push_back(static_cast<int>(std::find(lv.begin(), lv.end(), it->second) - lv.begin()));
    }
    if (!ok) continue;
    o.seed = static_cast<int>(std::find(seeds.begin(), seeds.end(), t->seed) - seeds.begin());
    o.y = v;
    p.obs.push_back(o);
    used[t->cell].push_back(t->seed);
  }
  if (notes) {
    if (failed) notes->push_back(std::to_string(failed) + " failed trial(s) left out");
    if (undefined) notes->push_back(std::to_string(undefined) + " trial(s) without the curve left out (value undefined)");
    if (never)
      notes->push_back(std::to_string(never) + " trial(s) that never reached the threshold left out (" + m.text() +
                       " = never has no place in a linear model; the estimates describe the trials that reached)");
  }
  if (short_cells) {
    std::set<std::string> seen;
    for (const std::string& cell : r.cells) {
      if (!seen.insert(cell).second) continue;
      const auto& have = used[cell];
      if (have.size() == seeds.size()) continue;
      std::string missing;
      for (auto s : seeds)
        if (std::find(have.begin(), have.end(), s) == have.end()) missing += (missing.empty() ? "" : ", ") + std::to_string(s);
      short_cells->push_back(cell + ": " + std::to_string(have.size()) + "/" + std::to_string(seeds.size()) +
                             " seeds analysed (missing seed " + missing + ")");
    }
  }
  return p;
}

std::vector<EffectsResult> analyse_study_effects(const StudyResults& r, const EffectsSpec& spec) {
  std::vector<EffectsResult> out;
  for (const Metric& m : spec.metrics) {
    std::vector<std::string> notes, short_cells;
    const EffectsProblem p = effects_problem(r, m, &notes, &short_cells);
    EffectsResult e;
    try {
      e = analyse_effects(p, spec.order, spec.ci, spec.resamples);
    } catch (const std::invalid_argument& ex) {
      e.factors = p.factors;
      e.notes.push_back(ex.what());
    }
    e.metric = m.text();
    e.notes.insert(e.notes.begin(), notes.begin(), notes.end());
    e.short_cells = short_cells;
    out.push_back(std::move(e));
  }
  return out;
}

StudyResults fraction_of(const StudyResults& r, const FractionSpec& f) {
  const std::vector<const TrialResult*> trials = trials_in_design_order(r);
  StudyResults out = r;
  out.trials.clear();
  out.unfinished.clear();
  if (trials.empty()) return out;
  // Factor order and letters as effects_problem's; -1 is the level of the first cell.
  const EffectsProblem p = effects_factors(r);
  const int k = static_cast<int>(p.factors.size());
  auto letter_of = [&](const std::string& l) {
    if (l.size() != 1 || l[0] < 'A' || l[0] >= 'A' + k)
      throw std::invalid_argument("fraction '" + f.name + "': '" + l + "' is not a factor letter (A.." +
                                  std::string(1, static_cast<char>('A' + k - 1)) + ")");
    return l[0] - 'A';
  };
  std::vector<std::pair<int, std::vector<int>>> gens;
  for (const auto& [g, w] : f.generators) {
    std::vector<int> word;
    for (char c : w) word.push_back(letter_of(std::string(1, c)));
    gens.emplace_back(letter_of(g), word);
  }
  // -1 is each factor's level in the design's first cell (r.cells.front(): its label lists
  // "factor=level" for every factor), the manifest's first listed level; a study that has not
  // stored that cell's trials still has its label.
  const std::string& label0 = r.cells.empty() ? trials.front()->cell : r.cells.front();
  std::vector<std::string> low(static_cast<std::size_t>(k));
  for (int i = 0; i < k; ++i) {
    const std::string& f = p.factors[static_cast<std::size_t>(i)];
    for (const std::string& l : p.levels[static_cast<std::size_t>(i)]) {
      const std::string key = f + "=" + l;
      for (std::size_t at = label0.find(key); at != std::string::npos; at = label0.find(key, at + 1)) {
        const bool starts = at == 0 || label0[at - 1] == ',';
        const bool ends = at + key.size() == label0.size() || label0[at + key.size()] == ',';
        if (starts && ends) low[static_cast<std::size_t>(i)] = l;
      }
    }
  }
  for (const auto& [g, word] : gens) {
    std::vector<int> all = word;
    all.push_back(g);
    for (int i : all)
      if (p.levels[static_cast<std::size_t>(i)].size() != 2)
        throw std::invalid_argument("fraction '" + f.name + "': factor " + std::string(1, static_cast<char>('A' + i)) +
                                    " (" + p.factors[static_cast<std::size_t>(i)] + ") has " +
                                    std::to_string(p.levels[static_cast<std::size_t>(i)].size()) +
                                    " levels; a regular fraction needs two");
  }
  for (const auto& [g, word] : gens) {
    std::vector<int> all = word;
    all.push_back(g);
    for (int i : all)
      if (low[static_cast<std::size_t>(i)].empty())
        throw std::invalid_argument("fraction '" + f.name + "': the first cell's label '" + label0 +
                                    "' names no level of " + p.factors[static_cast<std::size_t>(i)]);
  }
  auto sign = [&](const TrialResult& t, int i) {
    auto a = t.factors.find(p.factors[static_cast<std::size_t>(i)]);
    return a != t.factors.end() && a->second == low[static_cast<std::size_t>(i)] ? -1 : 1;
  };
  for (const TrialResult* t : trials) {
    bool in = true;
    for (const auto& [g, word] : gens) {
      int prod = 1;
      for (int i : word) prod *= sign(*t, i);
      in = in && sign(*t, g) == prod;
    }
    if (in) out.trials.push_back(*t);
  }
  return out;
}

InteractionMeans interaction_means(const EffectsProblem& p, int fa, int fb) {
  InteractionMeans im;
  im.a = p.factors[static_cast<std::size_t>(fa)];
  im.b = p.factors[static_cast<std::size_t>(fb)];
  im.a_levels = p.levels[static_cast<std::size_t>(fa)];
  im.b_levels = p.levels[static_cast<std::size_t>(fb)];
  std::vector<std::vector<double>> sum(im.b_levels.size(), std::vector<double>(im.a_levels.size(), 0.0));
  std::vector<std::vector<int>> n(im.b_levels.size(), std::vector<int>(im.a_levels.size(), 0));
  for (const auto& o : p.obs) {
    sum[static_cast<std::size_t>(o.level[static_cast<std::size_t>(fb)])][static_cast<std::size_t>(o.level[static_cast<std::size_t>(fa)])] += o.y;
    n[static_cast<std::size_t>(o.level[static_cast<std::size_t>(fb)])][static_cast<std::size_t>(o.level[static_cast<std::size_t>(fa)])] += 1;
  }
  im.mean = sum;
  for (std::size_t i = 0; i < sum.size(); ++i)
    for (std::size_t j = 0; j < sum[i].size(); ++j) im.mean[i][j] = n[i][j] ? sum[i][j] / n[i][j] : kNaN;
  return im;
}

}  // namespace erts::reports
