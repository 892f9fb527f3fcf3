// Plots with gnuplot: for each PlotSpec, a .dat (the numbers, from reports/curves) and a .gp
// script are written to the plots directory and `gnuplot` renders the PNG (pngcairo when this
// gnuplot has it, else png). Kept beside the PNG, the .dat and .gp let a reader restyle a figure
// without erts.
//
//   learning_curve(C)  one line per cell: mean over seeds, shaded 95% CI band; x = env steps
//   trace(C)           two panels: C (tau) on top, the `beside` curve (signal d) below
//   sweep(M, P)        metric M against the numeric parameter P: mean with 95% CI error bars
//                      where every seed reached, else the median (open circles); optional
//                      vertical marker at a number or at the median of a metric (typical d)
// `split: F` draws one PNG per level of F (plots/<name>_<level>.png).
#pragma once
#include <string>
#include <vector>

#include "core/results.hpp"
#include "reports/effects.hpp"
#include "reports/spec.hpp"

namespace erts::reports {

struct PlotOutput {
  std::string png;    // file name inside the plots directory
  std::string title;
  std::string error;  // non-empty when the plot could not be drawn (and why)
};

bool gnuplot_available();

// Writes plots/<name>[_<level>].{dat,gp,png}. Never throws for a missing curve or a gnuplot
// failure: the output carries the reason, and the report shows it.
std::vector<PlotOutput> write_plot(const StudyResults& r, const PlotSpec& p, const std::string& dir);

// The effects figures of one metric (reports/effects.hpp), stem "effects_<metric slug>":
//   <stem>_pareto      estimable effects sorted by |estimate|, bars with their 95% CI
//   <stem>_halfnormal  |estimate| against half-normal quantiles (Daniel 1959): effects far
//                      above the line through the small ones stand out from noise
//   <stem>_interaction_<AB>  the observed mean at each level pair of the `interactions`
//                      strongest estimable two-way interactions (one line per level of B)
std::vector<PlotOutput> write_effects_plots(const EffectsResult& e, const EffectsProblem& p, int interactions,
                                            const std::string& dir, const std::string& stem);

}  // namespace erts::reports
