#include "study/progress.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>


namespace erts::study {
namespace {

std::string clock_text(double s) {
  if (!std::isfinite(s) || s < 0) return "--:--";
  auto t = static_cast<long long>(s + 0.5);
  char buf[32];
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%lld:%02lld:%02lld", t / 3600, (t / 60) % 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%02lld:%02lld", t / 60, t % 60);
  return buf;
}

std::string short_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

}  // namespace

std::string headline(const TrialResult& r) {
  if (const Series* e = r.log.find("eval_return"); e && !e->empty())
    return "peak eval_return " + short_number(*std::max_element(e->y.begin(), e->y.end()));
  if (const Series* t = r.log.find("return"); t && !t->empty()) {
    std::size_t n = std::min<std::size_t>(10, t->y.size());
    double sum = 0;
    for (std::size_t i = t->y.size() - n; i < t->y.size(); ++i) sum += t->y[i];
    return "mean return (last " + std::to_string(n) + ") " + short_number(sum / double(n));
  }
  return "no curves";
}

Progress::Progress(std::ostream& out, bool terminal, std::size_t total, std::size_t skipped)
    : out_(out), terminal_(terminal), total_(total), skipped_(skipped), start_(Clock::now()),
      last_draw_(start_ - std::chrono::seconds(1)) {
  out_ << "erts: " << total_ << " trial(s) to run";
  if (skipped_) out_ << ", " << skipped_ << " already done (skipped)";
  out_ << "\n";
  out_.flush();
}

void Progress::tick(std::size_t running) {
  running_ = running;
  if (!terminal_) return;
  if (Clock::now() - last_draw_ < std::chrono::milliseconds(250)) return;
  draw(running);
}

void Progress::finished(const TrialResult& r) {
  ++done_;
  if (running_ > 0) --running_;
  std::string what = r.cell + " seed " + std::to_string(r.seed);
  if (r.status == "done")
    last_ = what + ": " + headline(r);
  else
    last_ = what + ": FAILED (" + r.error + ")";
  if (terminal_) {
    draw(running_);
    return;
  }
  char wall[32];
  std::snprintf(wall, sizeof wall, "%.2f s", r.wall_s);
  out_ << "[" << done_ << "/" << total_ << "] " << (r.status == "done" ? "done   " : "FAILED ")
       << what << "  " << wall << "  " << r.env_steps << " env steps  ";
  if (r.status == "done")
    out_ << headline(r) << "  digest " << r.digest;
  else
    out_ << r.error;
  out_ << "\n";
  out_.flush();
}

void Progress::draw(std::size_t running) {
  last_draw_ = Clock::now();
  double elapsed = std::chrono::duration<double>(last_draw_ - start_).count();
  double eta = done_ ? elapsed / double(done_) * double(total_ - done_) : NAN;
  constexpr int kWidth = 24;
  int filled = total_ ? static_cast<int>(kWidth * done_ / total_) : kWidth;
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(kWidth, '.');
  std::string line = "[" + bar + "] " + std::to_string(done_) + "/" + std::to_string(total_) +
                     " trials, " + std::to_string(running) + " running, " +
                     clock_text(elapsed) + " elapsed, ETA " + clock_text(eta);
  if (!last_.empty()) line += " | " + last_;
  if (line.size() > 160) line.resize(160);
  out_ << "\r\033[K" << line;
  out_.flush();
  drawn_ = true;
}

void Progress::close(std::size_t failed) {
  if (terminal_ && drawn_) out_ << "\n";
  double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
  out_ << "erts: " << done_ << " trial(s) run in " << clock_text(elapsed);
  if (failed) out_ << ", " << failed << " failed";
  out_ << "\n";
  out_.flush();
}

}  // namespace erts::study
