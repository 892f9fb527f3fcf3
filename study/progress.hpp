// Progress of `erts run` on stderr. On a terminal: one bar redrawn in place (trials done /
// total, running, elapsed, ETA, env steps/s, the latest finished trial and its headline
// metric), cut to the terminal's width (TIOCGWINSZ, else $COLUMNS, else 80) so that it never
// wraps. Otherwise (CI logs, pipes, a Slurm job's output): one plain line per finished trial,
// ending with the elapsed time and the ETA.
#pragma once
#include <chrono>
#include <cstdint>
#include <ostream>
#include <string>

#include "core/results.hpp"

namespace erts::study {

// The headline metric of a trial: its best evaluation mean ("peak eval_return 487.3"), or,
// without evaluations, the mean of its last 10 training returns.
std::string headline(const TrialResult& r);

class Progress {
 public:
  // total: trials to run now (skipped ones excluded); skipped: already done in the store.
  Progress(std::ostream& out, bool terminal, std::size_t total, std::size_t skipped);
  // Call often (the bar redraws at most 4 times a second).
  void tick(std::size_t running);
  // `running` as last ticked, minus the one that just finished.
  void finished(const TrialResult& r);
  // Ends the bar with a newline and a summary line.
  void close(std::size_t failed);
  // Ends the bar (SIGINT/SIGTERM): the caller prints what was stored.
  void interrupted();
  // The bar's line for `width` columns (exposed for tests).
  std::string line(std::size_t running, std::size_t width) const;

 private:
  // Seconds since the start, and the rest's ETA from the rate so far (NaN before a trial ends).
  double elapsed_s() const;
  double eta_s(double elapsed) const;
  void draw(std::size_t running);
  std::size_t width() const;
  using Clock = std::chrono::steady_clock;
  std::ostream& out_;
  bool terminal_;
  std::size_t total_, skipped_, done_ = 0, running_ = 0;
  std::int64_t env_steps_ = 0;  // of the trials finished in this run
  Clock::time_point start_, last_draw_;
  std::string last_;
  bool drawn_ = false;
};

}  // namespace erts::study
