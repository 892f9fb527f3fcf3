// Emitters of the effects table (reports/effects.hpp): formatting only.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "reports/csv.hpp"
#include "reports/effects.hpp"
#include "reports/format.hpp"
#include "reports/latex.hpp"

namespace erts::reports {
namespace {

// Decimals for a result's estimates: four significant digits of its largest |estimate|.
int digits_of(const EffectsResult& r) {
  double big = 0;
  for (const Effect& e : r.effects)
    if (e.estimable && std::isfinite(e.estimate)) big = std::max(big, std::fabs(e.estimate));
  if (big == 0) return 3;
  const int d = 3 - static_cast<int>(std::floor(std::log10(big)));
  return std::clamp(d, 0, 6);
}

std::string pct(double share) {
  if (!std::isfinite(share)) return "n/a";
  return fixed(100.0 * share, 1) + "%";
}

std::string md(std::string s) {
  std::string o;
  for (char c : s) {
    if (c == '|') o += "\\|";
    else if (c == '\n') o += ' ';
    else o += c;
  }
  return o;
}

std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

std::string model_text(const EffectsResult& r) {
  std::ostringstream o;
  const char* terms = r.order >= 3 ? "main effects, two- and three-way interactions"
                      : r.order == 2 ? "main effects and two-way interactions"
                                     : "main effects";
  o << "Linear model over the finished trials: intercept, " << terms
    << ", and a block per seed, indicator (one-hot) coding, solved by SuiteSparseQR: " << r.n << " trials, "
    << r.columns << " columns, numerical rank " << r.rank << ", " << r.df << " residual df, sigma = "
    << fixed(r.sigma, digits_of(r) + 1) << "; " << r.cells_run << " of the " << r.cells_full
    << " cells of the full grid ran. An effect is a difference between level means: a main effect is the "
       "mean at a level minus the mean at the base level, averaged over the other factors; a two-way "
       "interaction is half the difference of differences ((m_ab - m_a0 - m_0b + m_00) / 2, the +-1 "
       "product's contrast for two-level factors). 95% CI: "
    << r.ci_method << ". Share: Type II sum of squares of the term (adjusted for the seeds and every term "
       "not containing it) over the corrected total; with missing cells the shares need not add up to 100%.";
  return o.str();
}

}  // namespace

std::string markdown_effects(const EffectsResult& r) {
  std::ostringstream o;
  o << "### Effects on " << r.metric << "\n\n";
  if (r.effects.empty()) {
    o << "No effects estimated";
    if (!r.notes.empty()) o << ": " << md(join(r.notes, "; "));
    o << ".\n";
    return o.str();
  }
  o << model_text(r) << "\n\nFactors: " << md(join(r.letters_legend, ", ")) << ".";
  if (std::any_of(r.effects.begin(), r.effects.end(), [](const Effect& e) { return !e.aliases.empty(); }))
    o << " Higher-order aliases: interactions "
      << (r.alias_max_len >= static_cast<int>(r.factors.size()) ? std::string("")
                                                                 : "of up to " + std::to_string(r.alias_max_len) + " factors ")
      << "whose +-1 column over the cells that ran equals this effect's (two-level designs); the "
         "estimate assumes they are negligible.";
  o << "\n\n";
  const int d = digits_of(r);
  o << "| effect | word | contrast | estimate | 95% CI | share of variance | higher-order aliases |\n"
    << "|:--|:--|:--|--:|:--|--:|:--|\n";
  for (const Effect& e : r.effects) {
    o << "| " << md(e.name) << " | " << e.word << " | " << md(e.contrast) << " | ";
    if (e.estimable)
      o << fixed(e.estimate, d) << " | [" << fixed(e.ci_lo, d) << ", " << fixed(e.ci_hi, d) << "] | "
        << (e.share_shown ? pct(e.share) : "(term above)") << " | ";
    else
      o << md(e.status) << " | | | ";
    o << (e.aliases.empty() ? "" : join(e.aliases, ", ")) << " |\n";
  }
  o << "| seed blocks | | | | | " << pct(r.ss_total > 0 ? r.ss_seeds / r.ss_total : NAN) << " | |\n";
  o << "| residual | | | | | " << pct(r.ss_total > 0 ? r.ss_resid / r.ss_total : NAN) << " | |\n";
  if (!r.short_cells.empty()) {
    o << "\nCells short of seeds (analysed on what finished):\n\n";
    for (const std::string& s : r.short_cells) o << "- " << md(s) << "\n";
  }
  for (const std::string& n : r.notes) o << "\n> Note: " << md(n) << "\n";
  return o.str();
}

namespace {

std::string side_text(const Effect& e, int d) {
  if (!e.estimable) return md(e.status);
  return fixed(e.estimate, d) + " [" + fixed(e.ci_lo, d) + ", " + fixed(e.ci_hi, d) + "]";
}

const Effect* find_effect(const EffectsResult& r, const Effect& e) {
  for (const Effect& x : r.effects)
    if (x.name == e.name && x.contrast == e.contrast) return &x;
  return nullptr;
}

}  // namespace

std::string markdown_effects_beside(const EffectsResult& whole, const EffectsResult& part, const std::string& name) {
  std::ostringstream o;
  o << "### Effects on " << whole.metric << ": the whole design beside " << md(name) << "\n\n";
  if (whole.effects.empty() || part.effects.empty()) {
    o << "Not compared: "
      << md(join(whole.effects.empty() ? whole.notes : part.notes, "; ")) << "\n";
    return o.str();
  }
  o << "The whole design: " << whole.n << " trials in " << whole.cells_run << " cells, 95% CI "
    << whole.ci_method << ". " << md(name) << ": " << part.n << " trials in " << part.cells_run
    << " cells (the same trials), 95% CI " << part.ci_method
    << ". Where the fraction names an alias, its estimate is of the effect plus its aliases "
       "(higher-order aliases, assumed negligible, are listed in the fraction's own column); "
       "difference: the fraction's estimate minus the whole design's.\n\n";
  const int d = std::max(digits_of(whole), digits_of(part));
  o << "| effect | contrast | whole design | " << md(name) << " | difference | fraction's higher-order aliases |\n"
    << "|:--|:--|:--|:--|--:|:--|\n";
  for (const Effect& e : whole.effects) {
    const Effect* f = find_effect(part, e);
    o << "| " << md(e.name) << " | " << md(e.contrast) << " | " << side_text(e, d) << " | "
      << (f ? side_text(*f, d) : std::string("not in the fraction's model")) << " | "
      << (f && f->estimable && e.estimable ? fixed(f->estimate - e.estimate, d) : std::string()) << " | "
      << (f ? join(f->aliases, ", ") : std::string()) << " |\n";
  }
  return o.str();
}

std::string effects_beside_csv(const std::vector<EffectsResult>& whole, const std::vector<EffectsResult>& part,
                               const std::string& name, bool header) {
  std::ostringstream o;
  if (header)
    o << "metric,effect,contrast,whole_status,whole_estimate,whole_ci_lo,whole_ci_hi,fraction,"
         "fraction_status,fraction_estimate,fraction_ci_lo,fraction_ci_hi,fraction_aliases\n";
  auto side = [&](const Effect* e) {
    if (!e) return std::string("not in the model,,,");
    if (!e->estimable) return csv_field(e->status) + ",,,";
    return "estimated," + exact(e->estimate) + ',' + exact(e->ci_lo) + ',' + exact(e->ci_hi);
  };
  for (std::size_t i = 0; i < whole.size() && i < part.size(); ++i)
    for (const Effect& e : whole[i].effects) {
      const Effect* f = find_effect(part[i], e);
      o << csv_field(whole[i].metric) << ',' << csv_field(e.name) << ',' << csv_field(e.contrast) << ','
        << side(&e) << ',' << csv_field(name) << ',' << side(f) << ','
        << csv_field(f ? join(f->aliases, " ") : "") << '\n';
    }
  return o.str();
}

std::string latex_effects(const EffectsResult& r) {
  std::ostringstream o;
  const int d = digits_of(r);
  o << "% effects table: generated by erts (`erts report DIR` rewrites it); do not edit.\n"
    << "% Needs \\usepackage{booktabs}.\n"
    << "\\begin{table}[htbp]\n  \\centering\n  \\caption{Effects on " << latex_escape(r.metric)
    << ": differences between level means with 95\\% CI ("
    << latex_escape(r.ci_method.substr(0, r.ci_method.find(':'))) << "), share of variance (Type II SS)}\n"
    << "  \\begin{tabular}{lllrlrl}\n    \\toprule\n"
    << "    Effect & Word & Contrast & Estimate & 95\\% CI & Share & Higher-order aliases \\\\\n    \\midrule\n";
  for (const Effect& e : r.effects) {
    o << "    " << latex_escape(e.name) << " & " << e.word << " & " << latex_escape(e.contrast) << " & ";
    if (e.estimable)
      o << latex_escape(fixed(e.estimate, d)) << " & [" << latex_escape(fixed(e.ci_lo, d)) << ", "
        << latex_escape(fixed(e.ci_hi, d)) << "]"
        << " & " << (e.share_shown ? latex_escape(pct(e.share)) : "") << " & ";
    else
      o << "\\multicolumn{3}{l}{" << latex_escape(e.status) << "} & ";
    o << join(e.aliases, ", ") << " \\\\\n";
  }
  o << "    \\midrule\n    Seed blocks & & & & & " << latex_escape(pct(r.ss_total > 0 ? r.ss_seeds / r.ss_total : NAN))
    << " & \\\\\n    Residual & & & & & " << latex_escape(pct(r.ss_total > 0 ? r.ss_resid / r.ss_total : NAN))
    << " & \\\\\n    \\bottomrule\n  \\end{tabular}\n\\end{table}\n";
  return o.str();
}

std::string effects_csv(const std::vector<EffectsResult>& all) {
  std::ostringstream o;
  o << "metric,effect,word,contrast,status,estimate,se,ci_lo,ci_hi,ss_type2,share,aliases,ci_method\n";
  for (const EffectsResult& r : all) {
    for (const Effect& e : r.effects)
      o << csv_field(r.metric) << ',' << csv_field(e.name) << ',' << e.word << ',' << csv_field(e.contrast) << ','
        << csv_field(e.estimable ? "estimated" : e.status) << ',' << (e.estimable ? exact(e.estimate) : "") << ','
        << (e.estimable ? exact(e.se) : "") << ',' << (e.estimable ? exact(e.ci_lo) : "") << ','
        << (e.estimable ? exact(e.ci_hi) : "") << ',' << (e.estimable ? exact(e.ss) : "") << ','
        << (e.estimable ? exact(e.share) : "") << ',' << csv_field(join(e.aliases, " ")) << ','
        << csv_field(r.ci_method) << '\n';
    o << csv_field(r.metric) << ",seed blocks,,,,,,,," << exact(r.ss_seeds) << ','
      << (r.ss_total > 0 ? exact(r.ss_seeds / r.ss_total) : "") << ",,\n";
    o << csv_field(r.metric) << ",residual,,,,,,,," << exact(r.ss_resid) << ','
      << (r.ss_total > 0 ? exact(r.ss_resid / r.ss_total) : "") << ",,\n";
  }
  return o.str();
}

}  // namespace erts::reports
