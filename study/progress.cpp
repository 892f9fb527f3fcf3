#include "study/progress.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <sys/ioctl.h>
#include <unistd.h>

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
  env_steps_ += r.env_steps;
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
  const double elapsed = elapsed_s();
  out_ << "  (" << clock_text(elapsed) << " elapsed, ETA " << clock_text(eta_s(elapsed)) << ")\n";
  out_.flush();
}

double Progress::elapsed_s() const {
  return std::chrono::duration<double>(Clock::now() - start_).count();
}

double Progress::eta_s(double elapsed) const {
  return done_ ? elapsed / double(done_) * double(total_ - done_) : NAN;
}

std::size_t Progress::width() const {
  winsize ws{};
  if (::ioctl(STDERR_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0) return ws.ws_col;
  if (const char* c = std::getenv("COLUMNS")) {
    long v = std::strtol(c, nullptr, 10);
    if (v > 0) return static_cast<std::size_t>(v);
  }
  return 80;
}

std::string Progress::line(std::size_t running, std::size_t width) const {
  const double elapsed = elapsed_s();
  const double eta = eta_s(elapsed);
  char rate[48] = "";
  if (elapsed > 0 && env_steps_ > 0) {
    double r = double(env_steps_) / elapsed;
    if (r >= 1e6)
      std::snprintf(rate, sizeof rate, "%.1fM steps/s", r / 1e6);
    else if (r >= 1e4)
      std::snprintf(rate, sizeof rate, "%.0fk steps/s", r / 1e3);
    else
      std::snprintf(rate, sizeof rate, "%.0f steps/s", r);
  }
  // The bar shrinks first, then the latest trial is cut; the counts and the ETA stay.
  // Appended piece by piece: GCC 12 at -O3 warns (-Wrestrict, a false positive) on
  // `" " + std::to_string(n)`.
  std::string counts(1, ' ');
  counts += std::to_string(done_);
  counts += '/';
  counts += std::to_string(total_);
  counts += " trials, ";
  counts += std::to_string(running);
  counts += " running, ";
  counts += clock_text(elapsed);
  counts += " elapsed, ETA ";
  counts += clock_text(eta);
  if (*rate) counts += ", " + std::string(rate);
  const std::size_t usable = width > 1 ? width - 1 : 1;  // the last column would wrap
  if (counts.size() > usable) {  // a narrow terminal: the essentials only
    counts = " ";
    counts += std::to_string(done_);
    counts += '/';
    counts += std::to_string(total_);
    counts += ", ETA ";
    counts += clock_text(eta);
    if (*rate) counts += ", " + std::string(rate);
  }
  int bar_w = static_cast<int>(std::min<std::size_t>(24, usable > counts.size() + 12
                                                             ? usable - counts.size() - 2
                                                             : 0));
  if (bar_w < 6) bar_w = 0;
  std::string out;
  if (bar_w > 0) {
    int filled = total_ ? static_cast<int>(std::size_t(bar_w) * done_ / total_) : bar_w;
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(static_cast<std::size_t>(bar_w), '.');
    out.push_back('[');
    out += bar;
    out.push_back(']');
  }
  out += counts;
  if (!last_.empty()) out += " | " + last_;
  // Cut to `usable` columns, counting UTF-8 code points (a label may hold a tau) and never
  // splitting one.
  std::size_t cols = 0, i = 0;
  for (; i < out.size(); ++i) {
    if ((static_cast<unsigned char>(out[i]) & 0xC0) == 0x80) continue;
    if (cols == usable) break;
    ++cols;
  }
  out.resize(i);
  return out;
}

void Progress::draw(std::size_t running) {
  last_draw_ = Clock::now();
  out_ << "\r\033[K" << line(running, width());
  out_.flush();
  drawn_ = true;
}

void Progress::interrupted() {
  if (terminal_ && drawn_) out_ << "\n";
  out_.flush();
  drawn_ = false;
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
