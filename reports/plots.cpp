#include "reports/plots.hpp"
#include "reports/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "core/shell.hpp"
#include "reports/curves.hpp"
#include "reports/format.hpp"
#include "reports/stats.hpp"
#include "reports/table.hpp"

namespace erts::reports {
namespace fs = std::filesystem;
namespace {

std::string shell_quote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

// A gnuplot string literal in double quotes (titles, labels, file names); a line break is
// gnuplot's "\n" escape (a wrapped title's lines).
std::string gq(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '\n') {
      o += "\\n";
      continue;
    }
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

// A title over 80 characters is wrapped at spaces into lines of at most 80 (gnuplot centres it
// over the plot area, so a long one ran off the canvas's left edge when the legend sat right).
std::string wrap_title(const std::string& t, std::size_t width = 80) {
  if (t.size() <= width) return t;
  std::string out, line, word;
  auto flush_word = [&] {
    if (word.empty()) return;
    if (!line.empty() && line.size() + 1 + word.size() > width) {
      out += (out.empty() ? "" : "\n") + line;
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
    word.clear();
  };
  for (char c : t) {
    if (c == ' ') flush_word();
    else word += c;
  }
  flush_word();
  if (!line.empty()) out += (out.empty() ? "" : "\n") + line;
  return out;
}


std::string num(double v) { return std::isfinite(v) ? exact(v) : "NaN"; }

std::string terminal(int height = 620) {
  static const bool cairo = run_shell("gnuplot -e 'set terminal pngcairo' >/dev/null 2>&1") == 0;
  const std::string size = " size 1000," + std::to_string(height);
  return cairo ? "pngcairo" + size + " font \"sans,11\"" : "png truecolor" + size;
}

std::string slug(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '-') out += c;
    else if (!out.empty() && out.back() != '_') out += '_';
  }
  while (!out.empty() && out.back() == '_') out.pop_back();
  return out.empty() ? "level" : out;
}

const std::set<std::string> kEnvStepCurves = {"eval_return", "eval_length", "return", "length",
                                              "true_return"};

std::string default_xlabel(const std::vector<const TrialResult*>& trials, const std::string& curve) {
  if (kEnvStepCurves.count(curve)) return "env steps";
  for (const TrialResult* t : trials) {
    const auto& c = t->config;
    if (c.is_object() && c.contains("agent") && c["agent"].is_object() && c["agent"].contains("type"))
      return c["agent"]["type"] == "grpo" ? "iteration" : "env steps";
  }
  return "env steps";
}

// Axis words for the stable curve names (core/trial_log.hpp); others print as logged.
std::string axis_label(const std::string& curve) {
  static const std::map<std::string, std::string> words = {
      {"eval_return", "evaluation return (mean over eval episodes)"},
      {"eval_length", "evaluation episode length (steps)"},
      {"return", "training episode return"},
      {"true_return", "training episode return (unshaped)"},
      {"length", "training episode length (steps)"},
      {"tau", "temperature tau"},
      {"tau_s_mean", "per-state tau(s): mean over the rollout's states"},
      {"tau_s_std", "per-state tau(s): std over the rollout's states"},
      {"u_mean", "uncertainty u(s): mean over the rollout's states"},
      {"signal", "signal d"},
      {"loss", "loss"},
      {"group_mean_return", "group mean return"}};
  auto it = words.find(curve);
  return it == words.end() ? curve : it->second;
}

// The legend sits right of the plot; with long labels (over 28 characters) it goes below it, in
// two columns (one for labels over 50 characters, which two columns could not hold on the
// canvas's width), so that the plot area and the title keep the canvas's width. Below the plot,
// gnuplot leaves the boxed key no room of its own (its box would cover the x label's lower
// edge): the bottom margin, in character heights, holds the tick labels and the x label with
// their gaps (3), the key's rows, and its box with a gap (2).
std::string header(const std::string& title, std::size_t longest_label = 0, std::size_t entries = 0) {
  std::string key = "set key outside right top box\n";
  if (longest_label > 28) {
    const std::size_t cols = longest_label > 50 ? 1 : 2;
    key = "set key outside center bottom horizontal box maxcols " + std::to_string(cols) +
          "\nset bmargin " + std::to_string(3 + (entries + cols - 1) / cols + 2) + "\n";
  }
  return "set terminal " + terminal() + "\nset termoption noenhanced\nset encoding utf8\n" +
         "set title " + gq(wrap_title(title)) + "\nset grid\n" + key +
         "set style fill transparent solid 0.18 noborder\n";
}

// Writes the bands as gnuplot indices (blocks separated by two blank lines); returns the
// plot command drawing them.
// One colour per cell of the study (its place in the design order), the same in every plot of
// the study: Okabe-Ito's colour-blind-safe set without its yellow (faint on white), then
// darker extras.
std::string cell_colour(const std::vector<std::string>& cells, const std::string& label,
                        std::size_t fallback) {
  static const char* kColours[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00",
                                   "#56B4E9", "#000000", "#8C564B", "#7F7F7F", "#6A3D9A"};
  constexpr std::size_t n = sizeof kColours / sizeof kColours[0];
  auto it = std::find(cells.begin(), cells.end(), label);
  const std::size_t i = it == cells.end() ? fallback : static_cast<std::size_t>(it - cells.begin());
  return std::string("rgb \"") + kColours[i % n] + "\"";
}

// Steps in the millions print as "4.5e+06" on gnuplot's axis: a curve's x reaching 10,000 is
// drawn in thousands, one reaching 10^6 in millions (the .dat keeps the exact values; the
// plot's `using` divides), and the axis label says so.
struct XScale {
  double divisor = 1;
  std::string word;  // "", "thousands", "millions"
};

XScale x_scale(const std::vector<Band>& a, const std::vector<Band>& b) {
  double m = 0;
  for (const auto* bands : {&a, &b})
    for (const Band& band : *bands)
      for (double x : band.x)
        if (std::isfinite(x)) m = std::max(m, std::fabs(x));
  if (m >= 1e6) return {1e6, "millions"};
  if (m >= 1e4) return {1e3, "thousands"};
  return {};
}

std::string scaled_label(const std::string& label, const XScale& sc) {
  if (sc.word.empty()) return label;
  if (!label.empty() && label.back() == ')') return label + ", " + sc.word;
  return label + " (" + sc.word + ")";
}

std::string bands_data(std::ostream& dat, const std::vector<Band>& bands, const std::string& file,
                       int index0, const std::vector<std::string>& cells, const XScale& sc) {
  const std::string x = sc.divisor == 1 ? "1" : "($1/" + num(sc.divisor) + ")";
  std::string cmd;
  for (std::size_t i = 0; i < bands.size(); ++i) {
    const Band& b = bands[i];
    dat << "# " << b.label << "\n# x mean ci_lo ci_hi seeds\n";
    for (std::size_t k = 0; k < b.x.size(); ++k)
      dat << num(b.x[k]) << ' ' << num(b.mean[k]) << ' ' << num(b.lo[k]) << ' ' << num(b.hi[k]) << ' '
          << b.seeds[k] << '\n';
    dat << "\n\n";
    const std::string idx = std::to_string(index0 + static_cast<int>(i));
    const std::string lc = cell_colour(cells, b.label, i);
    cmd += std::string(cmd.empty() ? "" : ", \\\n     ") + gq(file) + " index " + idx +
           " using " + x + ":3:4 with filledcurves lc " + lc + " notitle, \\\n     " + gq(file) +
           " index " + idx + " using " + x + ":2 with lines lw 2 lc " + lc + " title " + gq(b.label);
  }
  return cmd;
}

std::string run_gnuplot(const std::string& dir, const std::string& stem) {
  const std::string cmd = "cd " + shell_quote(dir) + " && gnuplot " + shell_quote(stem + ".gp") +
                          " > " + shell_quote(stem + ".log") + " 2>&1";
  const int rc = run_shell(cmd);
  const fs::path png = fs::path(dir) / (stem + ".png");
  std::error_code ec;
  if (rc != 0 || !fs::exists(png) || fs::file_size(png, ec) == 0) {
    std::ifstream log(fs::path(dir) / (stem + ".log"));
    std::stringstream ss;
    ss << log.rdbuf();
    return "gnuplot failed (exit " + std::to_string(rc) + "): " + ss.str();
  }
  fs::remove(fs::path(dir) / (stem + ".log"), ec);
  return "";
}

PlotOutput draw(const std::vector<const TrialResult*>& trials, const StudyResults& r, const PlotSpec& p,
                const std::string& dir, const std::string& stem, const std::string& suffix) {
  PlotOutput out;
  out.png = stem + ".png";
  const std::string dat_name = stem + ".dat";
  std::ofstream dat(fs::path(dir) / dat_name);
  std::ostringstream gp;
  const std::string what = p.kind == PlotSpec::Kind::sweep ? p.metric->text() : p.curve;
  std::string title = p.title;
  if (title.empty()) {
    const std::string study = with_run_counts(r.title.empty() ? r.study : r.title, seeds_of(r));
    if (p.kind == PlotSpec::Kind::learning_curve) title = study + ": " + p.curve + ", mean over seeds and 95% CI";
    else if (p.kind == PlotSpec::Kind::trace) title = study + ": " + p.curve + (p.beside.empty() ? "" : " and " + p.beside) + " (mean over seeds, 95% CI)";
    else title = study + ": " + what + " against " + p.param;
  }
  title += suffix;
  out.title = title;
  gp << "# " << stem << ".gp: generated by erts from " << dat_name << "; gnuplot " << stem << ".gp\n";
  std::size_t longest = 0;
  std::set<std::string> cells;
  for (const TrialResult* t : trials) {
    longest = std::max(longest, t->cell.size());
    cells.insert(t->cell);
  }
  gp << header(title, p.kind == PlotSpec::Kind::sweep ? 0 : longest, cells.size()) << "set output " << gq(out.png)
     << "\n";

  if (p.kind == PlotSpec::Kind::sweep) {
    std::vector<SweepPoint> pts;
    try {
      pts = sweep_points(trials, *p.metric, p.param);
    } catch (const std::invalid_argument& e) {
      out.error = e.what();
      return out;
    }
    if (pts.empty()) {
      out.error = "no trials for this sweep";
      return out;
    }
    const bool drawable = std::any_of(pts.begin(), pts.end(), [](const SweepPoint& s) {
      return std::isfinite(s.mean) || (s.reached < s.n && std::isfinite(s.median));
    });
    if (!drawable) {
      out.error = p.metric->text() + " has no finite value at any " + p.param +
                  " level (no seed reached it, or no median did): nothing to plot";
      return out;
    }
    dat << "# " << p.param << " mean ci_lo ci_hi median(where some seeds never reached) n reached\n";
    for (const SweepPoint& s : pts)
      dat << num(s.x) << ' ' << num(s.mean) << ' ' << num(s.lo) << ' ' << num(s.hi) << ' '
          << (s.reached == s.n ? "NaN" : num(s.median)) << ' ' << s.n << ' ' << s.reached << '\n';
    gp << "set xlabel " << gq(p.xlabel.empty() ? p.param : p.xlabel) << "\n";
    gp << "set ylabel " << gq(p.ylabel.empty() ? what : p.ylabel) << "\n";
    if (p.log_x) gp << "set logscale x\n";
    gp << "set offsets graph 0.05, graph 0.05, graph 0.05, graph 0.05\n";
    std::optional<double> marker = p.marker;
    std::string marker_text;
    if (p.marker_metric) {
      std::vector<double> v;
      for (const TrialResult* t : trials)
        if (t->status == "done") v.push_back(evaluate(*p.marker_metric, t->log));
      std::vector<double> finite;
      for (double x : v)
        if (std::isfinite(x)) finite.push_back(x);
      if (!finite.empty()) {
        marker = median(finite);
        marker_text = "median " + p.marker_metric->text() + " = " + fixed(*marker, 3);
      }
    } else if (marker) {
      marker_text = p.param + " = " + fixed(*marker, 3);
    }
    std::string cmd = gq(dat_name) + " using 1:2:3:4 with yerrorlines lw 2 pt 7 lc 1 title " +
                      gq("mean, 95% CI");
    if (std::any_of(pts.begin(), pts.end(), [](const SweepPoint& s) { return s.reached < s.n; }))
      cmd += ", \\\n     " + gq(dat_name) + " using 1:5 with points pt 6 ps 1.5 lc 2 title " +
             gq("median (some seeds never reached)");
    if (marker && (!p.log_x || *marker > 0)) {
      gp << "set arrow from " << num(*marker) << ", graph 0 to " << num(*marker)
         << ", graph 1 nohead dt 2 lw 2 lc rgb \"gray30\"\n";
      cmd += ", \\\n     NaN with lines dt 2 lw 2 lc rgb \"gray30\" title " + gq(marker_text);
    }
    gp << "plot " << cmd << "\n";
  } else {
    const std::vector<Band> top = curve_bands(trials, p.curve, p.x_episodes);
    if (top.empty()) {
      out.error = "no finished trial logged the curve '" + p.curve + "'";
      return out;
    }
    std::vector<Band> bottom;
    if (p.kind == PlotSpec::Kind::trace && !p.beside.empty()) bottom = curve_bands(trials, p.beside, p.x_episodes);
    const XScale sc = x_scale(top, bottom);
    const std::string xlabel =
        scaled_label(!p.xlabel.empty() ? p.xlabel : p.x_episodes ? "episodes" : default_xlabel(trials, p.curve), sc);
    const std::string cmd_top = bands_data(dat, top, dat_name, 0, r.cells, sc);
    gp << "set xlabel " << gq(xlabel) << "\n";
    gp << "set ylabel " << gq(p.ylabel.empty() ? axis_label(p.curve) : p.ylabel) << "\n";
    if (bottom.empty()) {
      gp << "plot " << cmd_top << "\n";
    } else {
      const std::string cmd_bottom =
          bands_data(dat, bottom, dat_name, static_cast<int>(top.size()), r.cells, sc);
      gp << "set terminal " << terminal(900) << "\n";  // taller canvas for two panels
      gp << "set output " << gq(out.png) << "\n";
      gp << "set size 1,1\nset multiplot layout 2,1 title " << gq(wrap_title(title)) << "\nunset title\n";
      gp << "plot " << cmd_top << "\n";
      gp << "set ylabel " << gq(axis_label(p.beside)) << "\n";
      gp << "plot " << cmd_bottom << "\nunset multiplot\n";
    }
  }
  dat.close();
  {
    std::ofstream f(fs::path(dir) / (stem + ".gp"));
    f << gp.str();
  }
  if (!gnuplot_available()) {
    out.error = "gnuplot is not installed (the .dat and .gp files are written)";
    return out;
  }
  out.error = run_gnuplot(dir, stem);
  return out;
}

}  // namespace

bool gnuplot_available() {
  static const bool ok = run_shell("gnuplot --version >/dev/null 2>&1") == 0;
  return ok;
}

std::vector<PlotOutput> write_plot(const StudyResults& r, const PlotSpec& p, const std::string& dir) {
  fs::create_directories(dir);
  std::vector<const TrialResult*> trials;
  for (const TrialResult* t : trials_in_design_order(r)) {
    bool keep = p.cells.empty() || std::find(p.cells.begin(), p.cells.end(), t->cell) != p.cells.end();
    for (const auto& [k, level] : p.where) keep = keep && level_of(*t, k) == level;
    if (keep) trials.push_back(t);
  }
  std::vector<PlotOutput> out;
  if (p.split.empty()) {
    out.push_back(draw(trials, r, p, dir, p.name, ""));
    return out;
  }
  std::vector<std::string> levels;
  for (const TrialResult* t : trials) {
    const std::string l = level_of(*t, p.split);
    if (std::find(levels.begin(), levels.end(), l) == levels.end()) levels.push_back(l);
  }
  for (const std::string& l : levels) {
    std::vector<const TrialResult*> mine;
    for (const TrialResult* t : trials)
      if (level_of(*t, p.split) == l) mine.push_back(t);
    out.push_back(draw(mine, r, p, dir, p.name + "_" + slug(l), " (" + p.split + " = " + l + ")"));
  }
  return out;
}

std::vector<PlotOutput> write_effects_plots(const EffectsResult& e, const EffectsProblem& p, int interactions,
                                            const std::string& dir, const std::string& stem) {
  fs::create_directories(dir);
  std::vector<PlotOutput> out;
  std::vector<const Effect*> est;
  for (const Effect& x : e.effects)
    if (x.estimable && std::isfinite(x.estimate)) est.push_back(&x);
  std::stable_sort(est.begin(), est.end(), [](const Effect* a, const Effect* b) {
    return std::fabs(a->estimate) > std::fabs(b->estimate);
  });
  auto finish = [&](PlotOutput o, const std::string& name, const std::string& gp) {
    {
      std::ofstream f(fs::path(dir) / (name + ".gp"));
      f << gp;
    }
    if (!gnuplot_available()) o.error = "gnuplot is not installed (the .dat and .gp files are written)";
    else o.error = run_gnuplot(dir, name);
    out.push_back(o);
  };
  // An effect's label, by factor name ("ppo x width"), plus the compared levels when a factor
  // has more than two ("width: 128/32" is width 128 - 32), so that every bar has its own; quoted
  // for gnuplot's data files (the letters A, AB are in the report's effects table).
  auto label = [&](const Effect* x) {
    std::string l = x->name;
    bool multi = false;
    for (int f : x->factors) multi = multi || p.levels[static_cast<std::size_t>(f)].size() > 2;
    if (multi) {
      l += ": ";
      for (std::size_t q = 0; q < x->factors.size(); ++q)
        l += (q ? "/" : "") + p.levels[static_cast<std::size_t>(x->factors[q])][static_cast<std::size_t>(x->levels[q])];
    }
    std::replace(l.begin(), l.end(), '"', '\'');
    return "\"" + l + "\"";
  };
  if (est.empty()) {
    out.push_back({stem + "_pareto.png", "effects on " + e.metric, "no estimable effect to plot"});
    return out;
  }
  {  // Pareto chart
    const std::string name = stem + "_pareto";
    PlotOutput o{name + ".png",
                 "Effects on " + e.metric + ": differences between level means, sorted by |estimate|, 95% CI", ""};
    std::ofstream dat(fs::path(dir) / (name + ".dat"));
    dat << "# rank label estimate ci_lo ci_hi word\n";
    for (std::size_t i = 0; i < est.size(); ++i)
      dat << i << ' ' << label(est[i]) << ' ' << num(est[i]->estimate) << ' ' << num(est[i]->ci_lo) << ' '
          << num(est[i]->ci_hi) << ' ' << est[i]->word << "\n";
    dat.close();
    std::ostringstream gp;
    gp << "# " << name << ".gp: generated by erts from " << name << ".dat; gnuplot " << name << ".gp\n"
       << header(o.title) << "set output " << gq(o.png) << "\nunset key\nset style fill solid 0.5 border\n"
       << "set boxwidth 0.7\nset xtics rotate by -60 font \",9\"\nset xzeroaxis lt -1\n"
       << "set ylabel " << gq("effect on " + e.metric) << "\n"
       << "set xrange [-0.6:" << est.size() << "-0.4]\n"
       << "plot " << gq(name + ".dat") << " using 1:3:xtic(2) with boxes lc 1, \\\n     " << gq(name + ".dat")
       << " using 1:3:4:5 with yerrorbars pt 0 lw 1.5 lc rgb \"black\"\n";
    finish(o, name, gp.str());
  }
  {  // Half-normal plot: the five largest effects labelled, to the left of their points (they
     // are the rightmost, and a label to their right would run off the canvas)
    const std::string name = stem + "_halfnormal";
    PlotOutput o{name + ".png", "Half-normal plot of the effects on " + e.metric, ""};
    std::ofstream dat(fs::path(dir) / (name + ".dat"));
    dat << "# half_normal_quantile abs_estimate label (ascending |estimate|)\n";
    const std::size_t m = est.size();
    for (std::size_t i = 0; i < m; ++i) {
      const Effect* x = est[m - 1 - i];
      const double q = normal_quantile(0.5 + 0.5 * (static_cast<double>(i) + 0.5) / static_cast<double>(m));
      dat << num(q) << ' ' << num(std::fabs(x->estimate)) << ' ' << (i + 5 >= m ? label(x) : std::string("\"\"")) << '\n';
    }
    dat.close();
    std::ostringstream gp;
    gp << "# " << name << ".gp: generated by erts from " << name << ".dat; gnuplot " << name << ".gp\n"
       << header(o.title) << "set output " << gq(o.png) << "\nunset key\n"
       << "set xlabel \"half-normal quantile\"\nset ylabel " << gq("|effect| on " + e.metric) << "\n"
       << "set offsets graph 0.02, graph 0.1, graph 0.1, graph 0.02\n"
       << "plot " << gq(name + ".dat") << " using 1:2 with points pt 7 ps 1.2 lc 1, \\\n     " << gq(name + ".dat")
       << " using 1:2:3 with labels offset -1.2,0.4 right font \",9\"\n";
    finish(o, name, gp.str());
  }
  // Interaction plots of the strongest estimable two-way interactions.
  std::vector<std::vector<int>> done;
  for (const Effect* x : est) {
    if (static_cast<int>(done.size()) >= interactions) break;
    if (x->factors.size() != 2 || std::find(done.begin(), done.end(), x->factors) != done.end()) continue;
    done.push_back(x->factors);
    const InteractionMeans im = interaction_means(p, x->factors[0], x->factors[1]);
    const std::string name = stem + "_interaction_" + x->word;
    PlotOutput o{name + ".png", "Interaction " + im.a + " x " + im.b + " on " + e.metric + " (observed means)", ""};
    std::ofstream dat(fs::path(dir) / (name + ".dat"));
    std::string cmd;
    for (std::size_t b = 0; b < im.b_levels.size(); ++b) {
      dat << "# " << im.b << " = " << im.b_levels[b] << "\n# index " << im.a << " mean\n";
      for (std::size_t a = 0; a < im.a_levels.size(); ++a)
        dat << a << " \"" << im.a_levels[a] << "\" " << num(im.mean[b][a]) << '\n';
      dat << "\n\n";
      cmd += std::string(cmd.empty() ? "" : ", \\\n     ") + gq(name + ".dat") + " index " + std::to_string(b) +
             " using 1:3:xtic(2) with linespoints lw 2 pt 7 lc " + std::to_string(b + 1) + " title " +
             gq(im.b + " = " + im.b_levels[b]);
    }
    dat.close();
    std::ostringstream gp;
    gp << "# " << name << ".gp: generated by erts from " << name << ".dat; gnuplot " << name << ".gp\n"
       << header(o.title) << "set output " << gq(o.png) << "\nset xlabel " << gq(im.a) << "\nset ylabel "
       << gq(e.metric + " (mean over trials at the level pair)") << "\nset offsets graph 0.1, graph 0.1, graph 0.1, graph 0.1\n"
       << "plot " << cmd << "\n";
    finish(o, name, gp.str());
  }
  return out;
}

}  // namespace erts::reports
